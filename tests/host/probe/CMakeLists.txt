# Tests of host/probe: the HDR merge of simulated LDR brackets against the rendered radiance.
lightcap_add_test(host_probe_test SOURCES hdr_merge_test.cc DEPS lightcap::host lightcap::sim)
target_sources(host_probe_test PRIVATE blobs_from_brackets_test.cc)
target_compile_definitions(host_probe_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
add_dependencies(host_probe_test lightcap)
