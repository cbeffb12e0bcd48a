# Tests of host/render_check: Blender's units and conventions measured on one light over a floor, and lightcap
# render-check on the simulated default studio (Blender 3.4 from Debian: scripts/deps.sh; skipped, visibly, without).
lightcap_add_test(host_render_check_test
  SOURCES blender_units_test.cc render_check_test.cc
  DEPS lightcap::host lightcap::sim)
target_compile_definitions(host_render_check_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>"
                           LIGHTCAP_RENDER_CHECK_PY="$<TARGET_FILE_DIR:lightcap>/render_check.py")
add_dependencies(host_render_check_test lightcap)
