<!-- For test/rviz_demo_test.sh: the simulated robot (a short warehouse_loop)
     and the localizer, as demo.launch runs them but with a bounded duration;
     rviz is started by the test itself so that its log can be checked. -->
<launch>
  <arg name="sim_dir" doc="where the scenario is simulated (must not exist)"/>
  <arg name="duration_s" default="60"/>
  <arg name="scenario" default="warehouse_loop"/>

  <include file="$(find visualloc)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="output_dir" value="$(arg sim_dir)"/>
    <arg name="duration_s" value="$(arg duration_s)"/>
    <arg name="use_sim_time" value="true"/>
    <!-- Every image rendered before the clock starts: rendered while playing,
         a loaded run spent 10 of the 30 s of robot time rendering, and the
         shot came as the robot left the fixed view. -->
    <arg name="render_first" value="true"/>
  </include>

  <include file="$(find visualloc)/launch/visualloc.launch">
    <arg name="map_file" value="$(arg sim_dir)/map.yaml"/>
    <arg name="rig_file" value="$(arg sim_dir)/rig.yaml"/>
    <arg name="wait_for_files_s" value="600"/>
  </include>
</launch>
