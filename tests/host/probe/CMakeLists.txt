# Tests of host/probe: the HDR merge of simulated LDR brackets against the rendered radiance.
lightcap_add_test(host_probe_test SOURCES hdr_merge_test.cc DEPS lightcap::host lightcap::sim)
target_sources(host_probe_test PRIVATE blobs_from_brackets_test.cc)
target_compile_definitions(host_probe_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
add_dependencies(host_probe_test lightcap)
target_sources(host_probe_test PRIVATE response_recovery_test.cc)
# libgphoto2 for real: Directory Browse always; the vusb virtual camera from scripts/vusb.sh (skips without it).
lightcap_add_test(host_probe_camera_test SOURCES gphoto_camera_test.cc DEPS lightcap::host)
target_compile_definitions(host_probe_camera_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>"
                                                          LIGHTCAP_VUSB_DIR="${PROJECT_BINARY_DIR}/vusb")
add_dependencies(host_probe_camera_test lightcap)
