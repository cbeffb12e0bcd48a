# Tests of lightcap::edge.
# edge/detect: synthetic discs drawn in code (run under qemu in the aarch64 build); with the simulator, frames
# rendered from the default scenario.
lightcap_add_test(edge_detect_test SOURCES detect_test.cc detect_synthetic.cc DEPS lightcap::edge opencv_imgproc)
# The frame-source registry with nothing registered, as in the edge-only/aarch64 build (runs under qemu there).
lightcap_add_test(edge_source_registry_test SOURCES source_registry_test.cc DEPS lightcap::edge)
if(LIGHTCAP_BUILD_SIM AND TARGET lightcap_sim)
  lightcap_add_test(edge_detect_sim_test SOURCES detect_sim_test.cc DEPS lightcap::edge lightcap::sim)
  lightcap_add_test(edge_detect_siting_test SOURCES detect_siting_test.cc rendered_markers.cc
                    DEPS lightcap::edge lightcap::sim)
endif()
# The daemon and its delivery protocol (real processes over tcp://127.0.0.1, tests/edge/edge_process.h): the test
# receiver, the streaming/kill/restart/CURVE/control tests and the config tests. Without LIGHTCAP_BUILD_SIM the
# synthetic-source case checks that the unit refuses the kind instead; the others run under qemu in the aarch64 build.
add_executable(lightcap-test-receiver test_receiver.cc)
lightcap_target_defaults(lightcap-test-receiver)
target_link_libraries(lightcap-test-receiver PRIVATE lightcap::common lightcap::net cppzmq)
set_target_properties(lightcap-test-receiver PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
lightcap_add_test(edge_daemon_test SOURCES edge_daemon_test.cc edge_config_test.cc edge_process.cc
                  DEPS lightcap::edge lightcap::net opencv_imgcodecs LABELS edge)
add_dependencies(edge_daemon_test lightcap-edge lightcap-test-receiver)
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _lightcap_test_emulator)  # the children run through it too
if(LIGHTCAP_BUILD_SIM AND TARGET lightcap_sim)
  target_link_libraries(edge_daemon_test PRIVATE lightcap::sim)
  target_compile_definitions(edge_daemon_test PRIVATE LIGHTCAP_TEST_HAS_SIM=1)
endif()
target_compile_definitions(edge_daemon_test PRIVATE
  LIGHTCAP_EDGE_BIN="$<TARGET_FILE:lightcap-edge>"
  LIGHTCAP_TEST_RECEIVER_BIN="$<TARGET_FILE:lightcap-test-receiver>"
  "LIGHTCAP_TEST_EMULATOR=\"${_lightcap_test_emulator}\"")
# The features-level synthetic source (source.level: features): lightcap-edge streaming the simulator's
# FeatureFrames on the scenario clock, against the test receiver (native builds with the simulator only).
if(LIGHTCAP_BUILD_SIM AND TARGET lightcap_sim)
  lightcap_add_test(edge_synthetic_features_test SOURCES synthetic_features_test.cc edge_process.cc
                    DEPS lightcap::edge lightcap::net lightcap::sim lightcap::sim_edge_sources LABELS edge)
  add_dependencies(edge_synthetic_features_test lightcap-edge lightcap-test-receiver)
  # Marker positions through real units (issue 24): rendered frames replayed by the files source (PNG in every
  # pixel format, YUV4MPEG2 of every chroma subsampling), against the exact silhouettes.
  lightcap_add_test(edge_positions_test SOURCES edge_positions_test.cc rendered_markers.cc edge_process.cc
                    DEPS lightcap::edge lightcap::net lightcap::sim opencv_imgcodecs LABELS edge)
  add_dependencies(edge_positions_test lightcap-edge lightcap-test-receiver)
  target_compile_definitions(edge_positions_test PRIVATE
    LIGHTCAP_EDGE_BIN="$<TARGET_FILE:lightcap-edge>"
    LIGHTCAP_TEST_RECEIVER_BIN="$<TARGET_FILE:lightcap-test-receiver>"
    "LIGHTCAP_TEST_EMULATOR=\"${_lightcap_test_emulator}\"")
  target_compile_definitions(edge_synthetic_features_test PRIVATE
    LIGHTCAP_EDGE_BIN="$<TARGET_FILE:lightcap-edge>"
    LIGHTCAP_TEST_RECEIVER_BIN="$<TARGET_FILE:lightcap-test-receiver>"
    "LIGHTCAP_TEST_EMULATOR=\"${_lightcap_test_emulator}\"")
endif()
# The .deb: cpack -G DEB on this build, then dpkg-deb checks its name, architecture and contents.
find_program(LIGHTCAP_DPKG_DEB dpkg-deb)
if(LIGHTCAP_DPKG_DEB)
  add_test(NAME edge.deb_package
           COMMAND "${CMAKE_COMMAND}" -DBUILD_DIR=${PROJECT_BINARY_DIR} -DVERSION=${PROJECT_VERSION}
                   -DARCH=${LIGHTCAP_DEB_ARCH} -P "${CMAKE_CURRENT_SOURCE_DIR}/check_deb.cmake")
  set_tests_properties(edge.deb_package PROPERTIES LABELS "edge;package" TIMEOUT 120)
endif()
