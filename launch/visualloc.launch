<!-- The localizer node alone, with the documented defaults of
     config/visualloc.yaml. Included by robot.launch and demo.launch. -->
<launch>
  <arg name="map_file" doc="map.yaml: where the tags hang"/>
  <arg name="rig_file" doc="rig.yaml: the cameras (intrinsics, T_base_camera)"/>
  <arg name="config" default="$(find visualloc)/config/visualloc.yaml" doc="parameter file (every key documented)"/>
  <arg name="fusion" default="ekf" doc="ekf | seed | odometry"/>
  <arg name="odom_source" default="topic" doc="topic (nav_msgs/Odometry on odom) | tf (odom -> base_link)"/>
  <arg name="use_camera_info" default="false" doc="intrinsics from CAMERA/camera_info instead of the rig"/>
  <arg name="wait_for_files_s" default="0.0" doc="wait this long for the map and rig files to appear"/>
  <arg name="sightings_file" default="sightings.csv" doc="where ~log_sightings writes (relative: ROS_HOME)"/>
  <arg name="node_name" default="visualloc"/>
  <arg name="output" default="screen"/>
  <arg name="required" default="false" doc="shut the launch down if the node dies"/>

  <node pkg="visualloc" type="visualloc_node" name="$(arg node_name)" output="$(arg output)" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="map_file" value="$(arg map_file)"/>
    <param name="rig_file" value="$(arg rig_file)"/>
    <param name="fusion" value="$(arg fusion)"/>
    <param name="odom_source" value="$(arg odom_source)"/>
    <param name="use_camera_info" value="$(arg use_camera_info)"/>
    <param name="wait_for_files_s" type="double" value="$(arg wait_for_files_s)"/>
    <param name="sightings_file" value="$(arg sightings_file)"/>
  </node>
</launch>
