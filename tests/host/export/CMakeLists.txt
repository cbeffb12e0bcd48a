# Tests of host/export: the cone fit, and lightcap export on a simulated session checked by the Khronos glTF
# validator, a tinygltf round trip, an IES parse-back, three.js's IESLoader and the USD text.
lightcap_add_test(host_export_test
  SOURCES spot_cone_test.cc export_test.cc
  DEPS lightcap::host lightcap::sim)
target_compile_definitions(host_export_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>"
                           LIGHTCAP_NPM_TOOLS="${PROJECT_BINARY_DIR}/npm-tools"
                           LIGHTCAP_EXPORT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(host_export_test lightcap)
