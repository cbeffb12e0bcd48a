# lightcap::host and the lightcap CLI: ingest, calibration, registration, probe, lights, export.
lightcap_find(CLI11 DEBIAN libcli11-dev)
lightcap_add_executable(lightcap
  SOURCES cli/main.cc cli/version_command.cc cli/check_command.cc cli/log_command.cc cli/simulate_command.cc
  DEPS lightcap::common lightcap::sim CLI11::CLI11)
