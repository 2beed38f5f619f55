# pose (measure): per-tag IPPE candidates, the camera pose from all tags of an
# image, and the joint planar robot pose from all cameras (the measurement).
target_sources(visualloc_core PRIVATE joint_pose.cc)
visualloc_add_test(joint_pose_test joint_pose_test.cc)
# tag_pose / camera_pose: (being written) listed once they exist.
foreach(_f tag_pose camera_pose)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_f}.cc)
    target_sources(visualloc_core PRIVATE ${_f}.cc)
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_f}_test.cc)
    visualloc_add_test(${_f}_test ${_f}_test.cc)
  endif()
endforeach()
