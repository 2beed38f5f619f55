# The simulated robot visualloc_sim_node: plays a dataset folder (or a freshly
# simulated scenario) into ROS as the robot's cameras, odometry and tf would
# (launch/demo.launch, launch/sim.launch, the rostests of test/). It uses the
# node's ROS conversions (visualloc_ros_node) and the simulator library
# (visualloc_sim); the node itself never links the simulator.
add_executable(visualloc_sim_node sim_node_main.cc sim_node.cc sim_player.cc)
target_include_directories(visualloc_sim_node SYSTEM PRIVATE ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(visualloc_sim_node visualloc_ros_node visualloc_sim visualloc_core ${catkin_LIBRARIES} ${OpenCV_LIBS})
target_compile_options(visualloc_sim_node PRIVATE -Wall -Wextra)
# The sim node runs the `visualloc` tool to simulate a scenario: build it first.
add_dependencies(visualloc_sim_node visualloc)

install(TARGETS visualloc_sim_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
