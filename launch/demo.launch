<!-- The whole system with no robot and no bag: the simulated robot
     (visualloc_sim_node) drives the localizer, rviz shows both.
       roslaunch visualloc demo.launch                 # warehouse_loop, real time, rviz
       roslaunch visualloc demo.launch rviz:=false rate:=2 scenario:=kidnapped
       roslaunch visualloc demo.launch dataset:=/data/run1   # play a dataset folder instead
     The simulated dataset is written to a new folder in /tmp (removed at exit);
     the localizer waits for its map.yaml and rig.yaml, which come at once: the
     images are rendered while the robot drives (visualloc_sim_node), so that it
     moves within seconds of roslaunch (render_first:=true: the whole run first). -->
<launch>
  <arg name="rviz" default="true"/>
  <arg name="scenario" default="warehouse_loop"/>
  <arg name="seed" default="1"/>
  <arg name="dataset" default="" doc="play this dataset folder instead of simulating"/>
  <arg name="rate" default="1.0" doc="playback speed factor (sim time)"/>
  <arg name="fusion" default="ekf" doc="ekf | seed | odometry"/>
  <arg name="loop" default="false"/>
  <arg name="render_first" default="false" doc="render every image before playing (else while playing)"/>
  <arg name="sim_dir" default="/tmp/visualloc_demo_$(anon demo)" doc="where the scenario is simulated (must not exist)"/>
  <arg name="data_dir" value="$(eval sim_dir if dataset == '' else dataset)"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="visualloc" type="visualloc_sim_node" name="visualloc_sim" output="screen" required="true">
    <param name="dataset_dir" value="$(arg dataset)" if="$(eval dataset != '')"/>
    <param name="scenario" value="$(arg scenario)" if="$(eval dataset == '')"/>
    <param name="output_dir" value="$(arg sim_dir)" if="$(eval dataset == '')"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="rate" type="double" value="$(arg rate)"/>
    <param name="loop" value="$(arg loop)"/>
    <param name="render_first" value="$(arg render_first)"/>
  </node>

  <include file="$(find visualloc)/launch/visualloc.launch">
    <arg name="map_file" value="$(arg data_dir)/map.yaml"/>
    <arg name="rig_file" value="$(arg data_dir)/rig.yaml"/>
    <arg name="fusion" value="$(arg fusion)"/>
    <arg name="wait_for_files_s" value="900"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find visualloc)/config/demo.rviz"/>
</launch>
