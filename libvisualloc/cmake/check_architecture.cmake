# architecture_test (cmake -P, run by ctest): what the robot runs includes
# nothing of the simulator, the evaluation or the tests' helpers.
#   -DROOT=<repo root>
# Checked: every source and header of the robot library's folders
# (libvisualloc/src/<stage>/ and include/visualloc/<stage>/ for the stages of
# visualloc_core) and of the node (visualloc_ros/*, not visualloc_ros/sim/).
# Not checked: tests (*_test.cc, *_test_scene.h, which may use the simulator
# for their ground truth) and calibration/calibration_sweep.cc, which is built
# into visualloc_eval (src/eval/CMakeLists.txt). The link graph enforces the
# same for calls (-Wl,--no-undefined); this catches inline code in headers.
# Fails naming each file and line.
set(stages core camera map io detection pose fusion localizer calibration survey)
set(files "")
foreach(s ${stages})
  file(GLOB f "${ROOT}/libvisualloc/src/${s}/*.cc" "${ROOT}/libvisualloc/src/${s}/*.h"
              "${ROOT}/libvisualloc/include/visualloc/${s}/*.h")
  list(APPEND files ${f})
endforeach()
file(GLOB f "${ROOT}/visualloc_ros/*.cc" "${ROOT}/visualloc_ros/*.h")
list(APPEND files ${f})
list(FILTER files EXCLUDE REGEX "(_test\\.cc|_test_scene\\.h|/detection/synthetic_tag_image\\.(cc|h)|/calibration/calibration_sweep\\.cc)$")
list(LENGTH files n)
if(n LESS 50)
  message(FATAL_ERROR "architecture_test: only ${n} files found under ${ROOT}: wrong ROOT?")
endif()
set(bad "")
foreach(path ${files})
  file(STRINGS "${path}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<](visualloc/)?(sim|eval|testing)/")
  foreach(l ${lines})
    file(RELATIVE_PATH rel "${ROOT}" "${path}")
    string(APPEND bad "  ${rel}: ${l}\n")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "the robot library or the node includes the simulator, the evaluation or the test helpers:\n${bad}")
endif()
message(STATUS "architecture_test: ${n} files of the robot library and the node include no sim/, eval/ or testing/ header")
