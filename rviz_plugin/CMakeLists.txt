# rviz_plugin: the rviz displays of visualloc (library libvisualloc_rviz, listed
# in plugin_description.xml, exported by the root package.xml). Added by the
# root CMakeLists when catkin is found. The geometry comes from the core
# (visualloc/viz/, library visualloc_viz); the displays only draw it.
find_package(rviz REQUIRED)
find_package(pluginlib REQUIRED)
find_package(Qt5 REQUIRED COMPONENTS Core Widgets)

add_library(visualloc_rviz SHARED
  display_status.cc
  tag_visual.cc
  tag_map_display.cc
  camera_view_visual.cc
  camera_view_display.cc
  # headers with Q_OBJECT, for AUTOMOC
  tag_map_display.h
  camera_view_display.h)
set_target_properties(visualloc_rviz PROPERTIES AUTOMOC ON)
target_compile_options(visualloc_rviz PRIVATE -Wall -Wextra)
target_include_directories(visualloc_rviz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The generated message headers (visualloc/ImageDetections.h) and ROS/rviz/OGRE.
target_include_directories(visualloc_rviz SYSTEM PRIVATE
  ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION}
  ${catkin_INCLUDE_DIRS} ${rviz_INCLUDE_DIRS} ${pluginlib_INCLUDE_DIRS})
target_link_libraries(visualloc_rviz
  visualloc_viz visualloc_core ${rviz_LIBRARIES} ${pluginlib_LIBRARIES} ${catkin_LIBRARIES} Qt5::Core Qt5::Widgets)
add_dependencies(visualloc_rviz ${PROJECT_NAME}_generate_messages_cpp)

install(TARGETS visualloc_rviz
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES plugin_description.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/rviz_plugin)
