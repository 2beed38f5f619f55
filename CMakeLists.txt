# visualloc: one catkin package at the repo root (package.xml). It builds the
# ROS-free core first (libvisualloc/, a plain CMake project that also builds
# alone), then, when catkin is found, the node and the rviz plugin.
#   on the robot:   a catkin workspace with this repo in src/, catkin_make
#   core alone:     cmake -S libvisualloc -B build/core
cmake_minimum_required(VERSION 3.13)
project(visualloc)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(VISUALLOC_ROS_COMPONENTS
  roscpp tf2 tf2_ros tf2_geometry_msgs geometry_msgs nav_msgs sensor_msgs std_msgs std_srvs
  visualization_msgs diagnostic_msgs diagnostic_updater cv_bridge image_transport)
find_package(catkin QUIET COMPONENTS ${VISUALLOC_ROS_COMPONENTS} message_generation)

if(catkin_FOUND)
  # The node's messages (msg/): per-image detections for rviz and for logging.
  add_message_files(DIRECTORY msg FILES DetectedTag.msg ImageDetections.msg)
  generate_messages(DEPENDENCIES std_msgs geometry_msgs)
  catkin_package(
    INCLUDE_DIRS libvisualloc/include
    LIBRARIES visualloc_core
    CATKIN_DEPENDS ${VISUALLOC_ROS_COMPONENTS} message_runtime)
endif()

add_subdirectory(libvisualloc)

if(catkin_FOUND)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/visualloc_ros/CMakeLists.txt)
    add_subdirectory(visualloc_ros)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/rviz_plugin/CMakeLists.txt)
    add_subdirectory(rviz_plugin)
  endif()
  if(CATKIN_ENABLE_TESTING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
    add_subdirectory(test)
  endif()
  install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
  install(FILES package.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
else()
  message(STATUS "visualloc: catkin not found: building the ROS-free core only")
endif()
