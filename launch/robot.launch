<!-- On the robot: the localizer only. The camera drivers publish
     <camera>/image_raw (and <camera>/camera_info with use_camera_info) for each
     camera named in the rig file; the base publishes nav_msgs/Odometry on
     odom_topic (or tf odom -> base_link with odom_source:=tf).
       roslaunch visualloc robot.launch map_file:=/maps/hall.yaml rig_file:=/robot/rig.yaml
     Drivers with other topic names: include this file after
       <remap from="left/image_raw" to="/cam_left/image_raw"/>  (one per camera). -->
<launch>
  <arg name="map_file"/>
  <arg name="rig_file"/>
  <arg name="config" default="$(find visualloc)/config/visualloc.yaml"/>
  <arg name="fusion" default="ekf"/>
  <arg name="odom_source" default="topic"/>
  <arg name="odom_topic" default="odom"/>
  <arg name="use_camera_info" default="false"/>

  <remap from="odom" to="$(arg odom_topic)"/>
  <include file="$(find visualloc)/launch/visualloc.launch">
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="rig_file" value="$(arg rig_file)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="fusion" value="$(arg fusion)"/>
    <arg name="odom_source" value="$(arg odom_source)"/>
    <arg name="use_camera_info" value="$(arg use_camera_info)"/>
  </include>
</launch>
