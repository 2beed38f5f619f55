# localizer: detect -> measure -> fuse for live data, and the replay of a dataset folder.
target_sources(visualloc_core PRIVATE localizer.cc camera_detector.cc online_localizer.cc localizer_options.cc dataset_replay.cc
               output_smoother.cc suspicious_tags.cc fusion_modes.cc ekf_mode.cc report_outcomes.cc)
visualloc_add_test(localizer_test localizer_test.cc)
visualloc_add_test(long_relocalization_images_test relocalization_images_test.cc)
visualloc_add_test(online_localizer_test online_localizer_test.cc)
visualloc_add_test(localizer_options_test localizer_options_test.cc)
visualloc_add_test(localizer_arrival_model_test arrival_model_test.cc)
visualloc_add_test(localizer_output_smoother_test output_smoother_test.cc)
visualloc_add_test(localizer_suspicious_tags_test suspicious_tags_test.cc)
visualloc_add_test(localizer_report_outcomes_test report_outcomes_test.cc)
