# Fails when a source file breaks lightcap's layering (DESIGN §4):
#   common/ includes none of host/ edge/ sim/;  edge/ includes none of host/ sim/ (the edge is a small ARM program:
#   the simulator is never part of it);  sim/ includes none of host/ edge/, except sim/edge_sources/ (the
#   simulator's frame sources for the edge, which register into edge/'s registry) which includes no host/ and which
#   the rest of sim/ does not include;  proto/ imports only proto/;  host/solve/ (the estimation machinery) includes
#   no other folder of host/;  host/{lights,register,report,export} include no solver utility from host/calib/ (they
#   live in host/solve/; calib's calibration types and files stay theirs to include).
# Usage: cmake -DLIGHTCAP_SOURCE_DIR=<repo> -P cmake/check_layering.cmake   (exit code 1 on a violation, each one a
#   line "<file>: '<include line>' (<layer>/ must not depend on <forbidden>)"). tests/layering/ tests this check.
if(NOT LIGHTCAP_SOURCE_DIR)
  message(FATAL_ERROR "check_layering.cmake: set -DLIGHTCAP_SOURCE_DIR=<repository root>")
endif()
# "<layer>:<forbidden include prefixes, |-separated>[:<sub-folder of layer left to its own rule>]"; a prefix is a
# folder or a file name without its extension.
set(rules "common:host|edge|sim" "edge:host|sim" "sim:host|edge|sim/edge_sources:sim/edge_sources"
          "sim/edge_sources:host" "proto:host|edge|sim|common")
# host/solve/ is below every other folder of host/: each of them, as the tree has them, is forbidden to it.
file(GLOB host_entries RELATIVE "${LIGHTCAP_SOURCE_DIR}" "${LIGHTCAP_SOURCE_DIR}/host/*")
set(above_solve "")
foreach(entry IN LISTS host_entries)
  if(IS_DIRECTORY "${LIGHTCAP_SOURCE_DIR}/${entry}" AND NOT entry STREQUAL "host/solve")
    list(APPEND above_solve "${entry}")
  endif()
endforeach()
if(above_solve)
  list(JOIN above_solve "|" above_solve)
  list(APPEND rules "host/solve:${above_solve}")
endif()
# The solver utilities that once were calib's (issue #21): never again from host/calib/ for these.
set(calib_solver_utilities
    "host/calib/pose_manifold|host/calib/pose_conversion|host/calib/glog_quiet|host/calib/reprojection_cost")
foreach(layer host/lights host/register host/report host/export)
  list(APPEND rules "${layer}:${calib_solver_utilities}")
endforeach()
set(violations "")
foreach(rule IN LISTS rules)
  string(REPLACE ":" ";" parts "${rule}")
  list(GET parts 0 layer)
  list(GET parts 1 forbidden)
  list(LENGTH parts n)
  set(exempt "")
  if(n GREATER 2)
    list(GET parts 2 exempt)
  endif()
  file(GLOB_RECURSE files "${LIGHTCAP_SOURCE_DIR}/${layer}/*.h" "${LIGHTCAP_SOURCE_DIR}/${layer}/*.cc"
       "${LIGHTCAP_SOURCE_DIR}/${layer}/*.hpp" "${LIGHTCAP_SOURCE_DIR}/${layer}/*.cpp" "${LIGHTCAP_SOURCE_DIR}/${layer}/*.proto")
  foreach(f IN LISTS files)
    file(RELATIVE_PATH rel "${LIGHTCAP_SOURCE_DIR}" "${f}")
    if(exempt AND rel MATCHES "^${exempt}/")
      continue()
    endif()
    file(STRINGS "${f}" lines REGEX "^[ \t]*(#[ \t]*include|import)[ \t]*[\"<](${forbidden})[/.]")
    foreach(line IN LISTS lines)
      string(STRIP "${line}" line)
      list(APPEND violations "${rel}: '${line}' (${layer}/ must not depend on ${forbidden})")
    endforeach()
  endforeach()
endforeach()
if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "lightcap layering violated:\n  ${text}")
endif()
