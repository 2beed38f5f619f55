# pose (measure): per-tag IPPE candidates, the camera pose from all tags of an
# image, and the joint planar robot pose from all cameras (the measurement).
target_sources(visualloc_core PRIVATE tag_pose.cc camera_pose.cc joint_pose.cc)
visualloc_add_test(tag_pose_test tag_pose_test.cc)
visualloc_add_test(camera_pose_test camera_pose_test.cc)
visualloc_add_test(joint_pose_test joint_pose_test.cc)
