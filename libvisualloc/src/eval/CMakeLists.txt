# eval (library visualloc_eval): how far estimates are from the ground truth,
# the top-view plot, and the sweeps over randomized simulated worlds (they
# simulate, run the robot library and score it against the truth).
# (calibration_sweep.cc: the calibration on randomized simulated worlds,
# `visualloc bench calibration`.)
target_sources(visualloc_eval PRIVATE trajectory_metrics.cc trajectory_plot.cc world_sweep.cc world_sweep_bound.cc calibration_sweep.cc)

visualloc_add_test(eval_trajectory_metrics_test trajectory_metrics_test.cc)
visualloc_add_test(eval_cli_test evaluate_cli_test.cc)
# The localizer (ekf and seed) on randomized worlds against their truth.
visualloc_add_test(localizer_world_sweep_test world_sweep_test.cc)
# The same from rendered images: worlds 3 and 6 in a normal run, worlds 1-6 for scripts/benchmark.
visualloc_add_test(localizer_world_sweep_images_test world_sweep_images_test.cc)
# The calibration's honest sigmas on randomized worlds with correlated corner noise (a few seeds of `bench calibration`).
visualloc_add_test(calibration_sweep_test calibration_sweep_test.cc)
