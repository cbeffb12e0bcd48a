# lightcap::host and the lightcap CLI: ingest, calibration, registration, probe, lights, export.
lightcap_add_executable(lightcap SOURCES cli/main.cc DEPS lightcap::common)
