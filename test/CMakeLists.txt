# Tests of the ROS node (added by the root CMakeLists when catkin is found and
# CATKIN_ENABLE_TESTING). Built by `catkin_make tests`, run by ctest in the
# catkin build folder or by `catkin_make run_tests`.
find_package(rostest REQUIRED)

# Unit tests of the node's conversions and helpers (no ROS master).
catkin_add_gtest(ros_conversions_test ros_conversions_test.cc)
if(TARGET ros_conversions_test)
  target_link_libraries(ros_conversions_test visualloc_ros_node)
  target_compile_definitions(ros_conversions_test PRIVATE
    VISUALLOC_ROS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/ros_test_tmp")
endif()

catkin_add_gtest(ros_guided_detection_test ros_guided_detection_test.cc TIMEOUT 300)
if(TARGET ros_guided_detection_test)
  # (scores the guided detection against the simulator's truth: the evaluation library)
  target_link_libraries(ros_guided_detection_test visualloc_ros_node visualloc_eval)
  target_compile_definitions(ros_guided_detection_test PRIVATE
    VISUALLOC_ROS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/ros_test_tmp"
    VISUALLOC_CLI="$<TARGET_FILE:visualloc>")
  add_dependencies(ros_guided_detection_test visualloc)
endif()

# rostests: each launch file starts its nodes and a gtest node that checks them.
add_rostest_gtest(ros_node_options_test node_options.test node_options_test.cc)
target_link_libraries(ros_node_options_test visualloc_ros_node)
target_compile_definitions(ros_node_options_test PRIVATE
  VISUALLOC_NODE_EXE="$<TARGET_FILE:visualloc_node>"
  VISUALLOC_REPO_ROOT="${PROJECT_SOURCE_DIR}")
add_dependencies(ros_node_options_test visualloc_node)

foreach(_t warehouse_loop bad_input node_faults)
  add_rostest_gtest(ros_${_t}_test ${_t}.test ${_t}_test.cc)
  target_include_directories(ros_${_t}_test SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(ros_${_t}_test ${catkin_LIBRARIES})
  add_dependencies(ros_${_t}_test visualloc_node visualloc_sim_node visualloc ${PROJECT_NAME}_generate_messages_cpp)
endforeach()
target_link_libraries(ros_warehouse_loop_test visualloc_core)
# Same data, same estimates: the node against `visualloc localize` on the folder it played.
add_rostest_gtest(ros_node_vs_cli_test node_vs_cli.test node_vs_cli_test.cc)
target_include_directories(ros_node_vs_cli_test SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(ros_node_vs_cli_test visualloc_core ${catkin_LIBRARIES})
target_compile_definitions(ros_node_vs_cli_test PRIVATE VISUALLOC_CLI="$<TARGET_FILE:visualloc>")
add_dependencies(ros_node_vs_cli_test visualloc_node visualloc_sim_node visualloc ${PROJECT_NAME}_generate_messages_cpp)
# The same end-to-end checks with odometry from tf and intrinsics from CameraInfo.
add_rostest(alternative_inputs.test DEPENDENCIES ros_warehouse_loop_test)

# rviz plugin (issue 7): the simulated robot + localizer + rviz on config/demo.rviz,
# headless under Xvfb; checks plugin loading, display statuses and the screenshot's
# colours, and saves the screenshot (default: <repo>/build/screenshots/demo_rviz.png).
set(VISUALLOC_SCREENSHOT_DIR "${PROJECT_SOURCE_DIR}/build/screenshots" CACHE PATH
    "Where the rviz test saves its screenshot")
add_test(NAME rviz_demo
  COMMAND ${CATKIN_DEVEL_PREFIX}/env.sh ${CMAKE_CURRENT_SOURCE_DIR}/rviz_demo_test.sh
          --screenshot ${VISUALLOC_SCREENSHOT_DIR}/demo_rviz.png
          --logs ${CMAKE_CURRENT_BINARY_DIR}/rviz_demo_logs)
set_tests_properties(rviz_demo PROPERTIES TIMEOUT 480 SKIP_RETURN_CODE 77)
