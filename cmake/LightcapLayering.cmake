# Build-time layering check (DESIGN §4, cmake/check_layering.cmake): a target every library depends on, re-run on
# every build.
include_guard(GLOBAL)
add_custom_target(lightcap_layering_check
  COMMAND "${CMAKE_COMMAND}" -DLIGHTCAP_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P "${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake"
  COMMENT "Checking layering: edge/, common/, sim/ and proto/ never include host/; edge/ never includes sim/"
  VERBATIM)
