# pose (measure): per-tag IPPE candidates, the camera pose from all tags of an
# image, and the joint planar robot pose from all cameras (the measurement;
# its steps: joint_pose_steps.h).
target_sources(visualloc_core PRIVATE tag_pose.cc camera_pose.cc joint_pose.cc joint_pose_hypotheses.cc joint_pose_refine.cc)
visualloc_add_test(tag_pose_test tag_pose_test.cc)
visualloc_add_test(camera_pose_test camera_pose_test.cc)
visualloc_add_test(joint_pose_test joint_pose_test.cc)
