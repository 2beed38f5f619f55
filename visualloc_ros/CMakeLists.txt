# The ROS 1 node visualloc_node: a thin wrapper of the robot library
# visualloc_core (added by the root CMakeLists when catkin is found;
# catkin_package() and the messages are declared there). The simulated robot
# that feeds it in the demo and the rostests is in sim/.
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

# The node links the robot library only (visualloc_core, never the simulator).
install(TARGETS visualloc_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The simulated robot (sim/, visualloc_sim_node): links the simulator library.
add_subdirectory(sim)
