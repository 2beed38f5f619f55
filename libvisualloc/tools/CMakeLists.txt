# The `visualloc` command-line tool: one file per sub-command.
add_executable(visualloc
  visualloc_main.cc cli_args.cc output_guard.cc solver_args.cc
  cmd_simulate.cc cmd_detect.cc cmd_localize.cc cmd_evaluate.cc cmd_calibrate.cc cmd_survey.cc cmd_bench.cc
  bench_localize.cc bench_sweep.cc
  bench_survey.cc bench_calibration.cc)
target_include_directories(visualloc PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(visualloc SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The robot library, and the simulator and evaluation of `simulate`, `evaluate`, `bench`.
target_link_libraries(visualloc PRIVATE visualloc_eval visualloc_sim visualloc_core ${OpenCV_LIBS} apriltag::apriltag yaml-cpp Threads::Threads)

# CLI tests run the built tool (VISUALLOC_CLI).
visualloc_add_test(cli_detect_test cli_detect_test.cc)
if(TARGET cli_detect_test)
  add_dependencies(cli_detect_test visualloc)
endif()
visualloc_add_test(cli_localize_test cli_localize_test.cc)
if(TARGET cli_localize_test)
  add_dependencies(cli_localize_test visualloc)
endif()
visualloc_add_test(cli_outputs_test cli_outputs_test.cc)
if(TARGET cli_outputs_test)
  add_dependencies(cli_outputs_test visualloc)
endif()

# The figure tables of README.md and doc/sweeps.md are rendered from
# doc/figures.yaml (scripts/benchmark): a hand edit or a stale table fails here; the figures themselves are checked
# against the code by the end-to-end tests (src/testing/figures.h).
if(VISUALLOC_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME readme_figures_test
             COMMAND ${Python3_EXECUTABLE} ${_visualloc_repo_root}/scripts/lib/figures.py check
                     ${_visualloc_repo_root}/README.md ${_visualloc_repo_root}/doc/sweeps.md
                     ${_visualloc_repo_root}/doc/figures.yaml)
  endif()
endif()
