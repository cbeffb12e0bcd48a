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
