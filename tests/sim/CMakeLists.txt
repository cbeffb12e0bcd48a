# Tests of the simulator (sim/, not sim/render/): scenarios, features against OpenCV, sessions, the CLI.
lightcap_add_test(sim_test
  SOURCES scenario_test.cc features_test.cc session_test.cc handeye_test.cc
  DEPS lightcap::sim opencv_calib3d opencv_imgcodecs)
if(TARGET lightcap)
  # The CLI test runs the built `lightcap` binary.
  target_sources(sim_test PRIVATE cli_test.cc)
  target_compile_definitions(sim_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
  add_dependencies(sim_test lightcap)
endif()
# sim/render/'s own tests live in render/ (their owner's folder).
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt")
  add_subdirectory(render)
endif()
