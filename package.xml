<?xml version="1.0"?>
<package format="3">
  <name>visualloc</name>
  <version>0.1.0</version>
  <description>
    Localization of an industrial mobile robot from AprilTag fiducials seen by several
    cameras, fused with wheel odometry; offline refinement of the camera extrinsics.
    A ROS-free core (libvisualloc), a ROS 1 node and an rviz plugin.
  </description>
  <maintainer email="visualloc@example.com">visualloc developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- core (ROS-free) -->
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>apriltag</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>

  <!-- node -->
  <depend>roscpp</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- rviz plugin: exec_depend on rviz is what makes rviz list the plugin -->
  <depend>rviz</depend>
  <depend>pluginlib</depend>

  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <rviz plugin="${prefix}/rviz_plugin/plugin_description.xml"/>
  </export>
</package>
