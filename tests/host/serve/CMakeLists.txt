# The live host: the ingest core without a network, and lightcap serve with real lightcap-edge processes over
# tcp://127.0.0.1 (the reliability tests of issue 8; tests/edge/edge_process.h spawns the processes).
lightcap_add_test(host_serve_test SOURCES ingest_test.cc DEPS lightcap::host)
lightcap_add_test(host_serve_process_test SOURCES serve_process_test.cc ../../edge/edge_process.cc
                  DEPS lightcap::host lightcap::net)
add_dependencies(host_serve_process_test lightcap lightcap-edge)
target_compile_definitions(host_serve_process_test PRIVATE
  LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>"
  LIGHTCAP_EDGE_BIN="$<TARGET_FILE:lightcap-edge>"
  LIGHTCAP_TEST_RECEIVER_BIN=""
  LIGHTCAP_TEST_EMULATOR="")
# The soak (issue 23): 16 units × 30 fps for 10 minutes with random restarts. Label `soak`: excluded from the
# default ctest run (CMakePresets.json), run once by .ci/run (`ctest --preset soak`).
lightcap_add_test(host_serve_soak_test SOURCES soak_test.cc ../../edge/edge_process.cc
                  DEPS lightcap::host lightcap::net LABELS soak)
add_dependencies(host_serve_soak_test lightcap lightcap-edge)
target_compile_definitions(host_serve_soak_test PRIVATE
  LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>"
  LIGHTCAP_EDGE_BIN="$<TARGET_FILE:lightcap-edge>"
  LIGHTCAP_TEST_RECEIVER_BIN=""
  LIGHTCAP_TEST_EMULATOR="")
# Late and missing units (issue 23) and modes that stick (issue 24 item 4): real processes, then calibrate.
lightcap_add_test(host_serve_late_unit_test SOURCES late_unit_test.cc ../../edge/edge_process.cc
                  DEPS lightcap::host lightcap::net)
add_dependencies(host_serve_late_unit_test lightcap lightcap-edge)
target_compile_definitions(host_serve_late_unit_test PRIVATE
  LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>"
  LIGHTCAP_EDGE_BIN="$<TARGET_FILE:lightcap-edge>"
  LIGHTCAP_TEST_RECEIVER_BIN=""
  LIGHTCAP_TEST_EMULATOR="")
