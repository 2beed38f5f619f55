# eval (library visualloc_eval): how far estimates are from the ground truth,
# the top-view plot, and the sweeps over randomized simulated worlds (they
# simulate, run the robot library and score it against the truth).
target_sources(visualloc_eval PRIVATE trajectory_metrics.cc trajectory_plot.cc world_sweep.cc)
# The calibration's sweep over simulated worlds (calibration_sweep.cc) is
# listed by src/calibration/ with the calibration; it simulates, so it is
# built here, in the evaluation library, not in the robot's.
get_target_property(_visualloc_core_sources visualloc_core SOURCES)
set(_visualloc_calibration_sweep ${PROJECT_SOURCE_DIR}/src/calibration/calibration_sweep.cc)
if(NOT _visualloc_calibration_sweep IN_LIST _visualloc_core_sources)
  message(FATAL_ERROR "src/eval: ${_visualloc_calibration_sweep} is no longer a visualloc_core source: update src/eval/CMakeLists.txt")
endif()
list(REMOVE_ITEM _visualloc_core_sources ${_visualloc_calibration_sweep})
set_property(TARGET visualloc_core PROPERTY SOURCES ${_visualloc_core_sources})
target_sources(visualloc_eval PRIVATE ${_visualloc_calibration_sweep})

visualloc_add_test(eval_trajectory_metrics_test trajectory_metrics_test.cc)
visualloc_add_test(eval_cli_test evaluate_cli_test.cc)
# The localizer (ekf and seed) on randomized worlds against their truth.
visualloc_add_test(localizer_world_sweep_test world_sweep_test.cc)
