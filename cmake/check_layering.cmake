# Fails when a source file breaks lightcap's layering (DESIGN §4):
#   common/ includes none of host/ edge/ sim/;  edge/ includes none of host/ sim/ (the edge is a small ARM program:
#   the simulator is never part of it);  sim/ includes none of host/ edge/, except sim/edge_sources/ (the
#   simulator's frame sources for the edge, which register into edge/'s registry) which includes no host/ and which
#   the rest of sim/ does not include;  proto/ imports only proto/.
# Usage: cmake -DLIGHTCAP_SOURCE_DIR=<repo> -P cmake/check_layering.cmake   (exit code 1 on a violation, each one a
#   line "<file>: '<include line>' (<layer>/ must not depend on <forbidden>)"). tests/layering/ tests this check.
if(NOT LIGHTCAP_SOURCE_DIR)
  message(FATAL_ERROR "check_layering.cmake: set -DLIGHTCAP_SOURCE_DIR=<repository root>")
endif()
# "<layer>:<forbidden include prefixes, |-separated>[:<sub-folder of layer left to its own rule>]"
set(rules "common:host|edge|sim" "edge:host|sim" "sim:host|edge|sim/edge_sources:sim/edge_sources"
          "sim/edge_sources:host" "proto:host|edge|sim|common")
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
    file(STRINGS "${f}" lines REGEX "^[ \t]*(#[ \t]*include|import)[ \t]*[\"<](${forbidden})/")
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
