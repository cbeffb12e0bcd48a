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
# sim/edge_sources: the simulator's frame sources registered into the edge's registry (needs the edge too).
if(TARGET lightcap_sim_edge_sources)
  lightcap_add_test(sim_edge_sources_test SOURCES edge_sources/edge_sources_test.cc DEPS lightcap::sim_edge_sources)
endif()
# sim/render/'s own tests live in render/ (their owner's folder).
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt")
  add_subdirectory(render)
endif()
