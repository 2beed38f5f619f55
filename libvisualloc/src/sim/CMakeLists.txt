# sim (library visualloc_sim): the simulated warehouse (scenarios as data), ground truth, odometry
# with AGV errors, sightings and rendered images.
target_sources(visualloc_sim PRIVATE
  scenario_yaml.cc scenario_parser.cc scenario_search.cc world.cc visibility.cc
  route_trajectory.cc odometry_simulator.cc simulator.cc image_renderer.cc dataset_writer.cc
  random_world.cc survey_drive.cc calibration_drive.cc)
# Built-in scenarios: the source tree's folder, and the installed one.
target_compile_definitions(visualloc_sim PRIVATE
  VISUALLOC_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  VISUALLOC_INSTALL_SCENARIO_DIR="${CMAKE_INSTALL_PREFIX}/share/visualloc/scenarios")
visualloc_add_test(sim_scenario_test scenario_test.cc)
visualloc_add_test(sim_visibility_test visibility_test.cc)
visualloc_add_test(sim_odometry_test odometry_simulator_test.cc)
visualloc_add_test(sim_simulator_test simulator_test.cc)
visualloc_add_test(sim_image_renderer_test image_renderer_test.cc)
visualloc_add_test(long_sim_images_test simulated_images_test.cc)
visualloc_add_test(sim_random_world_test random_world_test.cc)
# The survey drive of a scenario's world (visualloc bench survey --survey-drive): both ways, slowly, the world kept.
visualloc_add_test(sim_survey_drive_test survey_drive_test.cc)
# The calibration drive of a scenario's world (README "How to drive"): every side up and down, turns on the spot.
visualloc_add_test(sim_calibration_drive_test calibration_drive_test.cc)
