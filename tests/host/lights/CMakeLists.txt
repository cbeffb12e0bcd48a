# Tests of host/lights: matching on the large scenario, accuracy on the default studio (true and registered
# poses), degenerate inputs, lights.json, and the estimate / compare CLI as processes.
lightcap_add_test(host_lights_test
  SOURCES lights_session.cc matching_test.cc accuracy_test.cc falloff_test.cc degenerate_test.cc lights_file_test.cc
          cli_lights_test.cc radiometric_test.cc blob_detector_test.cc image_pipeline_test.cc systematic_test.cc
          rig_offset_test.cc
  DEPS lightcap::host lightcap::sim)
target_compile_definitions(host_lights_test PRIVATE LIGHTCAP_CLI_PATH="$<TARGET_FILE:lightcap>")
add_dependencies(host_lights_test lightcap)
