# Tests of host/report: the floor illuminance model (analytic), and lightcap report on a simulated session — the
# page self-contained, its plots decodable, the estimated floor illuminance against the truth's, headless Chromium.
lightcap_add_test(host_report_test
  SOURCES floor_illuminance_test.cc report_test.cc
  DEPS lightcap::host lightcap::sim)
target_compile_definitions(host_report_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
add_dependencies(host_report_test lightcap)
