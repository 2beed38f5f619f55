# survey: the tag map from a drive's sightings (+ odometry), Ceres; reuses
# the calibration's problem, costs and odometry links (log -> survey -> map).
target_sources(visualloc_core PRIVATE
  map_comparison.cc
  survey_anchors.cc
  survey_covariance.cc
  survey_initialization.cc
  survey_problem.cc
  tag_survey.cc
  survey_tag_placement.cc
  survey_flip_ambiguity.cc
  survey_result.cc
  survey_report.cc)
visualloc_add_test(survey_map_comparison_test map_comparison_test.cc)
# The analytic sighting cost against automatic differentiation.
visualloc_add_test(survey_costs_test survey_costs_test.cc)
# Against the simulator's truth (a 100 s drive each).
visualloc_add_test(survey_test tag_survey_test.cc)
# A tag whose two planar poses fit alike is flagged and its sigma covers both.
visualloc_add_test(survey_flip_ambiguity_test survey_flip_ambiguity_test.cc)
# A 6-lap survey drive, then the localizer on the surveyed map (~10,000 sightings).
visualloc_add_test(survey_localize_test survey_localize_test.cc)
# Issue 16's goal on randomized worlds driven as a survey, and warehouse_survey
# without anchors (~3 min in Release: long_).
visualloc_add_test(long_survey_random_world_test long_survey_random_world_test.cc)
# warehouse_survey surveyed, then its first lap localized from rendered
# images on the true and on the surveyed map (~3 min in Release: long_).
visualloc_add_test(long_survey_localize_images_test long_survey_localize_images_test.cc)
# On the real data sets (skipped where ../shared/data is absent).
visualloc_add_test(survey_real_data_test survey_real_data_test.cc)
# The CLI end to end (runs the built `visualloc`).
visualloc_add_test(survey_cli_test survey_cli_test.cc)
if(TARGET survey_cli_test)
  add_dependencies(survey_cli_test visualloc)
endif()
