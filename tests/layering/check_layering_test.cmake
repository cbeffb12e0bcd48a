# Tests cmake/check_layering.cmake on the fixture tree next to this file (never compiled): it must fail, naming each
# forbidden include with its file (edge/ → sim/, sim/edge_sources/ → host/, sim/ → edge/ and sim/edge_sources/,
# host/solve/ → host/calib/, host/lights/ → host/calib/glog_quiet.h), and must not name the allowed ones (edge/ →
# common/, sim/edge_sources/ → edge/, host/calib/ → host/solve/, host/lights/ → a calibration type of host/calib/).
# Then it must pass on the real tree.
# Usage: cmake -DLIGHTCAP_SOURCE_DIR=<repo> -P tests/layering/check_layering_test.cmake
set(check "${LIGHTCAP_SOURCE_DIR}/cmake/check_layering.cmake")
set(fixture "${CMAKE_CURRENT_LIST_DIR}/fixture")

execute_process(COMMAND "${CMAKE_COMMAND}" -DLIGHTCAP_SOURCE_DIR=${fixture} -P "${check}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "check_layering passed on the fixture, which has forbidden includes:\n${out}${err}")
endif()
set(expected
    "edge/source/simulated_source.cc: '#include \"sim/scenario.h\"' (edge/ must not depend on host|sim)"
    "sim/edge_sources/host_user.cc: '#include \"host/calib/calibration.h\"' (sim/edge_sources/ must not depend on host)"
    "sim/core.cc: '#include \"edge/source/frame.h\"'"
    "sim/core.cc: '#include \"sim/edge_sources/edge_sources.h\"'"
    "host/solve/uses_calib.cc: '#include \"host/calib/calibration_data.h\"' (host/solve/ must not depend on"
    "host/lights/solver_user.cc: '#include \"host/calib/glog_quiet.h\"' (host/lights/ must not depend on")
foreach(line IN LISTS expected)
  string(FIND "${err}" "${line}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "check_layering did not report\n  ${line}\nit said:\n${err}")
  endif()
endforeach()
foreach(allowed "allowed_source.cc" "registered_source.cc" "common/clean.h" "sim/scenario.h\"' (sim/"
                "host/calib/calibrator.cc" "calibration_report.h" "host/solve/pose_manifold.h")
  string(FIND "${err}" "${allowed}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "check_layering reported an allowed include (${allowed}):\n${err}")
  endif()
endforeach()
string(REGEX MATCHALL "must not depend on" reported "${err}")
list(LENGTH reported n)
if(NOT n EQUAL 6)
  message(FATAL_ERROR "check_layering reported ${n} violations on the fixture, expected 6:\n${err}")
endif()

execute_process(COMMAND "${CMAKE_COMMAND}" -DLIGHTCAP_SOURCE_DIR=${LIGHTCAP_SOURCE_DIR} -P "${check}"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_layering fails on the real tree:\n${err}")
endif()
message(STATUS "check_layering: 6 violations found in the fixture, none in ${LIGHTCAP_SOURCE_DIR}")
