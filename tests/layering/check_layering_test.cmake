# Tests cmake/check_layering.cmake on the fixture tree next to this file (never compiled): it must fail, naming each
# forbidden include with its file (edge/ → sim/, sim/edge_sources/ → host/, sim/ → edge/ and sim/edge_sources/), and
# must not name the allowed ones (edge/ → common/, sim/edge_sources/ → edge/). Then it must pass on the real tree.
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
    "sim/core.cc: '#include \"sim/edge_sources/edge_sources.h\"'")
foreach(line IN LISTS expected)
  string(FIND "${err}" "${line}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "check_layering did not report\n  ${line}\nit said:\n${err}")
  endif()
endforeach()
foreach(allowed "allowed_source.cc" "registered_source.cc" "common/clean.h" "sim/scenario.h\"' (sim/")
  string(FIND "${err}" "${allowed}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "check_layering reported an allowed include (${allowed}):\n${err}")
  endif()
endforeach()
string(REGEX MATCHALL "must not depend on" reported "${err}")
list(LENGTH reported n)
if(NOT n EQUAL 4)
  message(FATAL_ERROR "check_layering reported ${n} violations on the fixture, expected 4:\n${err}")
endif()

execute_process(COMMAND "${CMAKE_COMMAND}" -DLIGHTCAP_SOURCE_DIR=${LIGHTCAP_SOURCE_DIR} -P "${check}"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_layering fails on the real tree:\n${err}")
endif()
message(STATUS "check_layering: 4 violations found in the fixture, none in ${LIGHTCAP_SOURCE_DIR}")
