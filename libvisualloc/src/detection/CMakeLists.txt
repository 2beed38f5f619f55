# detection: libapriltag behind TagDetector (corners in our pixel convention),
# and the guided search around predicted tags (the robot library)...
target_sources(visualloc_core PRIVATE tag_detector.cc guided_detector.cc)
# ...and a small renderer of tags with known poses for the tests: not the
# robot's, so in the simulator's library.
target_sources(visualloc_sim PRIVATE synthetic_tag_image.cc)
visualloc_add_test(tag_detector_test tag_detector_test.cc)
visualloc_add_test(guided_detector_test guided_detector_test.cc)
if(TARGET tag_detector_test)
  # The real-data test's tolerance depends on the libapriltag release (see there).
  string(REPLACE "." ";" _apriltag_version_list "${apriltag_VERSION}.0.0")
  list(GET _apriltag_version_list 0 _apriltag_major)
  list(GET _apriltag_version_list 1 _apriltag_minor)
  target_compile_definitions(tag_detector_test PRIVATE
    VISUALLOC_APRILTAG_VERSION_MAJOR=${_apriltag_major} VISUALLOC_APRILTAG_VERSION_MINOR=${_apriltag_minor})
endif()
