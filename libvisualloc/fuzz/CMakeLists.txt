# fuzz: the libFuzzer targets (VISUALLOC_FUZZ=ON, clang) and the gtest that
# replays their committed crash cases (test/fuzz_regressions/<target>/) in
# every build. Both call the same entry functions (fuzz_entries.h).
# Running them: run_fuzzers.sh (scripts/test runs it for about a minute).
if(NOT VISUALLOC_BUILD_TESTS AND NOT VISUALLOC_FUZZ)
  return()
endif()

add_library(visualloc_fuzz_entries STATIC
  entries.cc yaml_entries.cc csv_entry.cc detector_entry.cc)
target_compile_options(visualloc_fuzz_entries PRIVATE -Wall -Wextra)
# (the scenario fuzzer reads the simulator's scenario files)
target_link_libraries(visualloc_fuzz_entries PUBLIC visualloc_sim visualloc_core)

visualloc_add_test(fuzz_regression_test fuzz_regression_test.cc)
visualloc_add_test(fuzz_entries_test fuzz_entries_test.cc)
foreach(t fuzz_regression_test fuzz_entries_test)
  if(TARGET ${t})
    target_link_libraries(${t} visualloc_fuzz_entries)
  endif()
endforeach()

if(VISUALLOC_FUZZ)
  # One fuzzer per entry: fuzz_<name> calls visualloc::fuzz::<function>.
  foreach(pair map_yaml:mapYaml rig_yaml:rigYaml scenario_yaml:scenarioYaml csv:csvFile
               detector:detectorImage)
    string(REPLACE ":" ";" pair "${pair}")
    list(GET pair 0 name)
    list(GET pair 1 function)
    add_executable(fuzz_${name} fuzzer_main.cc)
    target_compile_definitions(fuzz_${name} PRIVATE VISUALLOC_FUZZ_ENTRY=${function})
    target_link_libraries(fuzz_${name} visualloc_fuzz_entries)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
  # Writes detector seeds (the fuzzer's input format) from real images.
  add_executable(fuzz_detector_seeds detector_seeds.cc)
  target_include_directories(fuzz_detector_seeds SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(fuzz_detector_seeds ${OpenCV_LIBS})
  add_custom_target(fuzzers DEPENDS fuzz_map_yaml fuzz_rig_yaml fuzz_scenario_yaml fuzz_csv
                                    fuzz_detector fuzz_detector_seeds visualloc)
endif()
