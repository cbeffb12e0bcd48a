# The lightcap CLI run as a real process: exit codes, one-line errors, outputs.
lightcap_add_test(host_cli_test SOURCES cli_test.cc DEPS lightcap::common)
target_compile_definitions(host_cli_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
add_dependencies(host_cli_test lightcap)
