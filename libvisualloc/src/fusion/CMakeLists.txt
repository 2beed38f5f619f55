# fusion: the EKF (default) and the 2015 thesis algorithm (seed).
target_sources(visualloc_core PRIVATE ekf_filter.cc seed_fusion.cc)
visualloc_add_test(ekf_filter_test ekf_filter_test.cc)
visualloc_add_test(seed_fusion_test seed_fusion_test.cc)
visualloc_add_test(ekf_odometry_error_test odometry_error_test.cc)
