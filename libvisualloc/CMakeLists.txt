# libvisualloc: the ROS-free core. Builds alone (cmake -S libvisualloc -B b)
# or as part of the top-level catkin package. Never includes a ROS header.
cmake_minimum_required(VERSION 3.13)
project(libvisualloc VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 17)
endif()
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VISUALLOC_BUILD_TESTS "Build the core's unit, real-data and CLI tests" ON)
option(VISUALLOC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The libFuzzer targets of fuzz/ (clang only). Implies VISUALLOC_SANITIZE and
# adds coverage instrumentation to everything built here.
option(VISUALLOC_FUZZ "Build the libFuzzer targets (clang; with ASan + UBSan)" OFF)
# Real data from public projects (read-only); tests that need it skip
# themselves, saying why, where it is absent (a user's clone has none).
get_filename_component(_visualloc_repo_root "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
set(VISUALLOC_SHARED_DATA "${_visualloc_repo_root}/../shared/data" CACHE PATH
    "Folder of the shared real data sets (apriltag-test-images, tagslam-stereo, ...)")

if(VISUALLOC_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "VISUALLOC_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()
if(VISUALLOC_SANITIZE OR VISUALLOC_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VISUALLOC_FUZZ)
  # Coverage for libFuzzer in the library; the fuzzers link its runtime.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(apriltag REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# The libraries, each a shared library that links only the ones above it, so
# the link graph holds the architecture (-Wl,--no-undefined: a library that
# calls into one it does not link fails to link, e.g. the core into the sim):
#   visualloc_core   what the robot links (the node, the CLI): core, camera,
#                    map, io, detection, pose, fusion, localizer, calibration,
#                    survey (the robot's own map from its own drive; it shares
#                    the calibration's problem and costs, src/calibration/).
#   visualloc_sim    the simulated warehouse (src/sim) and the tag-image
#                    renderer of the tests (src/detection/synthetic_tag_image).
#   visualloc_eval   errors against the ground truth, the top-view plot, and
#                    the sweeps over simulated worlds (src/eval); links the sim.
#   visualloc_viz    geometry and state of the rviz displays (src/viz).
#   visualloc_testing  INTERFACE: the tests' helpers (src/testing/*.h).
# Each src/<stage>/CMakeLists.txt adds its sources to its library by name.
set(VISUALLOC_PRIVATE_DEPS ${OpenCV_LIBS} apriltag::apriltag Ceres::ceres yaml-cpp Threads::Threads)
function(visualloc_add_library name)
  add_library(${name} SHARED "")
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_include_directories(${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(${name} PUBLIC Eigen3::Eigen ${ARGN} PRIVATE ${VISUALLOC_PRIVATE_DEPS})
  if(NOT VISUALLOC_SANITIZE AND NOT VISUALLOC_FUZZ)
    # (the sanitizer runtimes are linked into executables only)
    target_link_options(${name} PRIVATE -Wl,--no-undefined)
  endif()
endfunction()
visualloc_add_library(visualloc_core)
visualloc_add_library(visualloc_sim visualloc_core)
visualloc_add_library(visualloc_eval visualloc_sim visualloc_core)
visualloc_add_library(visualloc_viz visualloc_core)
add_library(visualloc_testing INTERFACE)
target_include_directories(visualloc_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(visualloc_testing INTERFACE visualloc_eval visualloc_sim visualloc_core)

if(VISUALLOC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  # ctest's wall-clock limit per test binary, in seconds: a guard against a
  # hang, not a speed check (speed is measured by `visualloc bench`). It must
  # hold on a loaded machine: with two test runs and a CPU-bound process on
  # each core, the longest Release binary (random_world_calibration_test) took
  # 1118 s and extrinsic_calibration_test under ASan 1401 s (past the old 900 s
  # limit). scripts/test sets 3600 s for the ASan build, 5-15x slower.
  set(VISUALLOC_TEST_TIMEOUT_S 1800 CACHE STRING "ctest timeout per test binary, in seconds (a hang guard)")
  if(NOT VISUALLOC_TEST_TIMEOUT_S MATCHES "^[1-9][0-9]*$")
    message(FATAL_ERROR "VISUALLOC_TEST_TIMEOUT_S must be a positive whole number of seconds, not '${VISUALLOC_TEST_TIMEOUT_S}'")
  endif()
endif()

# The end-to-end tests: the tool run over whole simulated drives and the sweeps
# over random worlds (minutes each in Release, about 10x that under the
# sanitizers). With VISUALLOC_BUILD_LONG_TESTS=OFF they are neither built nor
# registered: scripts/test's ASan + UBSan build does that, to keep CI within
# its time; the code they drive is run there by each module's unit tests, and
# these tests run in the Release build (scripts/test step 1). One list, here.
option(VISUALLOC_BUILD_LONG_TESTS "Build the end-to-end tests (whole drives, random-world sweeps)" ON)
set(VISUALLOC_LONG_TESTS
  long_sim_images_test long_relocalization_images_test long_survey_random_world_test
  long_survey_localize_images_test cli_localize_test calibrate_cli_test random_world_calibration_test
  calibration_time_offset_test survey_test survey_localize_test localizer_world_sweep_test
  localizer_world_sweep_images_test calibration_sweep_test intrinsics_calibration_test)
# ctest's estimated cost (seconds, Release, loaded machine): with -j, ctest starts
# the costliest first, so that the longest binary does not start last on a fresh
# build that has no timings of its own yet (a scheduling hint, no limit).
set(VISUALLOC_TEST_COSTS
  random_world_calibration_test=1118 calibrate_cli_test=599 cli_localize_test=554
  long_survey_localize_images_test=414 localizer_world_sweep_images_test=303
  long_survey_random_world_test=281 long_relocalization_images_test=268
  calibration_time_offset_test=207 survey_localize_test=182 extrinsic_calibration_test=88
  calibration_uncertainty_test=34)

# visualloc_add_test(<name> <sources>...): a gtest next to the code it tests.
# One ctest entry a binary (several binaries simulate a drive once for all
# their cases in a shared fixture: an entry a case would redo it a case), run
# whole: any failed case fails the entry, whatever else was skipped. Each run
# writes its cases to <build>/gtest_results/<name>.xml (GTEST_OUTPUT), from
# which scripts/test (scripts/lib/count_tests.py) counts passed, failed and
# skipped cases, each skip with its reason.
function(visualloc_add_test name)
  if(NOT VISUALLOC_BUILD_TESTS)
    return()
  endif()
  if(NOT VISUALLOC_BUILD_LONG_TESTS AND name IN_LIST VISUALLOC_LONG_TESTS)
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_include_directories(${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  # Tests may use the simulator and the evaluation (their ground truth) and the
  # helpers of src/testing; the libraries themselves never do.
  target_link_libraries(${name} visualloc_testing visualloc_viz ${VISUALLOC_PRIVATE_DEPS}
                        GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    VISUALLOC_SHARED_DATA="${VISUALLOC_SHARED_DATA}"
    VISUALLOC_REPO_ROOT="${_visualloc_repo_root}"
    VISUALLOC_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/test_tmp"
    VISUALLOC_CLI="$<TARGET_FILE:visualloc>")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${VISUALLOC_TEST_TIMEOUT_S}
    ENVIRONMENT "GTEST_OUTPUT=xml:${CMAKE_BINARY_DIR}/gtest_results/${name}.xml")
  foreach(_cost IN LISTS VISUALLOC_TEST_COSTS)
    if(_cost MATCHES "^${name}=([0-9]+)$")
      set_tests_properties(${name} PROPERTIES COST ${CMAKE_MATCH_1})
    endif()
  endforeach()
endfunction()

# The robot library and the node include no simulator, evaluation or test
# helper header (the link graph catches calls; this, inline code).
if(VISUALLOC_BUILD_TESTS)
  add_test(NAME architecture_test
           COMMAND ${CMAKE_COMMAND} -DROOT=${_visualloc_repo_root} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_architecture.cmake)
endif()

# The pipeline, one folder a stage: detect -> measure (pose) -> fuse; log ->
# calibrate; and the simulator and evaluation every claim is measured on.
add_subdirectory(src/core)
add_subdirectory(src/camera)
add_subdirectory(src/map)
add_subdirectory(src/io)
add_subdirectory(src/detection)
add_subdirectory(src/pose)
add_subdirectory(src/fusion)
add_subdirectory(src/localizer)
add_subdirectory(src/calibration)
add_subdirectory(src/survey)
add_subdirectory(src/sim)
add_subdirectory(src/eval)
add_subdirectory(src/viz)
add_subdirectory(tools)
add_subdirectory(fuzz)

install(TARGETS visualloc_core visualloc_sim visualloc_eval visualloc_viz visualloc
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin)
install(DIRECTORY include/ DESTINATION include)
install(DIRECTORY scenarios/ DESTINATION share/visualloc/scenarios)
