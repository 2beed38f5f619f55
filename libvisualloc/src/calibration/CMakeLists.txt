# calibration: extrinsics T_base_camera from logged tag sightings (Ceres).
target_sources(visualloc_core PRIVATE
  extrinsic_calibration.cc
  frame_initialization.cc
  frame_selection.cc
  odometry_links.cc
  handeye_initialization.cc
  calibration_outliers.cc
  calibration_odometry_noise.cc
  calibration_guards.cc
  calibration_result.cc
  calibration_problem.cc
  calibration_covariance.cc
  calibration_uncertainty.cc
  calibration_split_half.cc
  calibration_time_offset.cc
  calibration_report.cc
  calibration_intrinsics.cc)
visualloc_add_test(extrinsic_calibration_test extrinsic_calibration_test.cc)
# The CLI end to end (runs the built `visualloc`: simulate, calibrate).
visualloc_add_test(calibrate_cli_test calibrate_cli_test.cc)
if(TARGET calibrate_cli_test)
  add_dependencies(calibrate_cli_test visualloc)
endif()
# The odometry noise model against the simulated odometry (Monte Carlo).
visualloc_add_test(calibration_odometry_links_test odometry_links_test.cc)
# The calibration on randomized worlds (sim/random_world.h) against their truth.
visualloc_add_test(random_world_calibration_test random_world_calibration_test.cc)
# Honest standard deviations and the split-half check on the real data.
visualloc_add_test(calibration_uncertainty_test calibration_uncertainty_test.cc)
# Camera time offsets recovered in simulation.
visualloc_add_test(calibration_time_offset_test time_offset_test.cc)
# --refine-intrinsics: intrinsics recovered in simulation, the observability refusal, EuRoC against its factory values.
visualloc_add_test(intrinsics_calibration_test intrinsics_calibration_test.cc)
# --refine-intrinsics through the CLI (runs the built `visualloc`).
visualloc_add_test(intrinsics_cli_test intrinsics_cli_test.cc)
if(TARGET intrinsics_cli_test)
  add_dependencies(intrinsics_cli_test visualloc)
endif()
