# eval: how far estimates are from the ground truth, and the top-view plot.
target_sources(visualloc_core PRIVATE trajectory_metrics.cc trajectory_plot.cc)
visualloc_add_test(eval_trajectory_metrics_test trajectory_metrics_test.cc)
visualloc_add_test(eval_cli_test evaluate_cli_test.cc)
