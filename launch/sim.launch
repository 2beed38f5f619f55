<!-- The simulated robot alone: plays a dataset folder, or simulates a scenario
     first, into ROS (images + camera_info per camera, odom, ground truth, /clock
     when use_sim_time). -->
<launch>
  <arg name="scenario" default="warehouse_loop" doc="simulated when dataset_dir is empty"/>
  <arg name="seed" default="1"/>
  <arg name="dataset_dir" default="" doc="play this dataset folder instead of simulating"/>
  <arg name="output_dir" default="" doc="where to simulate (a new folder); empty: /tmp"/>
  <arg name="keep_dataset" default="false"/>
  <arg name="render_first" default="false" doc="render every image before playing (else while playing)"/>
  <arg name="rate" default="1.0" doc="playback speed (!= 1 needs use_sim_time)"/>
  <arg name="duration_s" default="0" doc="play only this much robot time (0: all)"/>
  <arg name="loop" default="false"/>
  <arg name="use_sim_time" default="true"/>
  <arg name="image_encoding" default="mono8"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <node pkg="visualloc" type="visualloc_sim_node" name="visualloc_sim" output="screen" required="true">
    <param name="dataset_dir" value="$(arg dataset_dir)" if="$(eval dataset_dir != '')"/>
    <param name="scenario" value="$(arg scenario)" if="$(eval dataset_dir == '')"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="keep_dataset" value="$(arg keep_dataset)"/>
    <param name="render_first" value="$(arg render_first)"/>
    <param name="rate" type="double" value="$(arg rate)"/>
    <param name="duration_s" type="double" value="$(arg duration_s)"/>
    <param name="loop" value="$(arg loop)"/>
    <param name="image_encoding" value="$(arg image_encoding)"/>
  </node>
</launch>
