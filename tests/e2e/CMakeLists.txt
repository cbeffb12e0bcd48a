# End-to-end: the README's main command (lightcap demo) with real processes, checked against the truth.
lightcap_add_test(e2e_demo_test SOURCES demo_test.cc DEPS lightcap::host yaml-cpp LABELS e2e)
add_dependencies(e2e_demo_test lightcap lightcap-edge)
target_compile_definitions(e2e_demo_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
# Studio scale through the live path and honest endings of demo and run (issue 23).
lightcap_add_test(e2e_scale_test SOURCES scale_test.cc DEPS lightcap::host LABELS e2e)
add_dependencies(e2e_scale_test lightcap lightcap-edge)
target_compile_definitions(e2e_scale_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
# Registration on rendered witness frames through real lightcap-edge units (issue 24; native, with the simulator).
if(LIGHTCAP_BUILD_SIM AND TARGET lightcap_sim)
  lightcap_add_test(e2e_edge_registration_test
    SOURCES edge_registration_test.cc ../edge/edge_process.cc ../host/register/sim_session.cc
    DEPS lightcap::host lightcap::sim lightcap::net opencv_imgcodecs LABELS e2e)
  add_dependencies(e2e_edge_registration_test lightcap-edge lightcap-test-receiver)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _lightcap_e2e_emulator)
  target_compile_definitions(e2e_edge_registration_test PRIVATE
    LIGHTCAP_EDGE_BIN="$<TARGET_FILE:lightcap-edge>"
    LIGHTCAP_TEST_RECEIVER_BIN="$<TARGET_FILE:lightcap-test-receiver>"
    "LIGHTCAP_TEST_EMULATOR=\"${_lightcap_e2e_emulator}\"")
endif()
