# End-to-end: the README's main command (lightcap demo) with real processes, checked against the truth.
lightcap_add_test(e2e_demo_test SOURCES demo_test.cc DEPS lightcap::host LABELS e2e)
add_dependencies(e2e_demo_test lightcap lightcap-edge)
target_compile_definitions(e2e_demo_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
# Studio scale through the live path and honest endings of demo and run (issue 23).
lightcap_add_test(e2e_scale_test SOURCES scale_test.cc DEPS lightcap::host LABELS e2e)
add_dependencies(e2e_scale_test lightcap lightcap-edge)
target_compile_definitions(e2e_scale_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
