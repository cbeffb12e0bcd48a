# lightcap import as a process: the errors of docs/import.md, and real recordings through import + calibrate.
lightcap_add_test(host_import_test SOURCES import_errors_test.cc real_import_test.cc video_import_test.cc
                  DEPS lightcap::host lightcap::common opencv_calib3d opencv_videoio yaml-cpp)
target_compile_definitions(host_import_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
add_dependencies(host_import_test lightcap)
