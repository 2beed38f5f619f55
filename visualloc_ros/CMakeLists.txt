# The ROS 1 node(s): thin wrappers of the core (added by the root CMakeLists
# when catkin is found; catkin_package() and the messages are declared there).
set(VISUALLOC_ROS_LIB_SOURCES
  msg_conversion.cc
  image_conversion.cc
  tf_bridge.cc
  strict_params.cc
  node_options.cc
  node_diagnostics.cc
  sightings_log.cc
  debug_image.cc
  camera_input.cc
  node.cc)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)

# Everything but main() in a static library, so that tests can link it.
add_library(visualloc_ros_node STATIC ${VISUALLOC_ROS_LIB_SOURCES})
target_include_directories(visualloc_ros_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(visualloc_ros_node SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(visualloc_ros_node PUBLIC visualloc_core ${catkin_LIBRARIES} ${OpenCV_LIBS} Threads::Threads)
target_compile_options(visualloc_ros_node PRIVATE -Wall -Wextra)
add_dependencies(visualloc_ros_node ${PROJECT_NAME}_generate_messages_cpp)

add_executable(visualloc_node node_main.cc)
target_link_libraries(visualloc_node visualloc_ros_node)

# The simulated robot: plays a dataset (or a freshly simulated scenario) into ROS.
add_executable(visualloc_sim_node sim_node_main.cc sim_node.cc sim_player.cc)
target_include_directories(visualloc_sim_node SYSTEM PRIVATE ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(visualloc_sim_node visualloc_ros_node visualloc_core ${catkin_LIBRARIES} ${OpenCV_LIBS})
target_compile_options(visualloc_sim_node PRIVATE -Wall -Wextra)
# The sim node runs the `visualloc` tool to simulate a scenario: build it first.
add_dependencies(visualloc_sim_node visualloc)

install(TARGETS visualloc_node visualloc_sim_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
