# Fuzzing (docs/fuzzing.md). Two builds use this folder:
#  - LIGHTCAP_FUZZ=ON (clang; scripts/fuzz.sh): the libFuzzer targets. scripts/fuzz.sh instruments proto, common and
#    host_files too (CMAKE_CXX_FLAGS -fsanitize=fuzzer-no-link,address,undefined), so coverage reaches into the
#    code under test. lightcap-fuzz-envelope and -record_log are the wire decoders; lightcap-fuzz-<reader> one per
#    reader of tests/fuzz/reader_contract.h (one source, reader_fuzz.cc, its check chosen by a definition).
#  - the ordinary build with tests: fuzz_reader_contract_test runs every committed seed through every reader.
set(_lightcap_fuzz_common_readers studio session truth captures blobs response handeye_points calibration)
set(_lightcap_fuzz_host_readers lights probe_poses hand_eye radiometric serve_json control image blob_pixels
                                 multiview)
set(_lightcap_fuzz_checks_studio CheckStudio)
set(_lightcap_fuzz_checks_session CheckSession)
set(_lightcap_fuzz_checks_truth CheckTruth)
set(_lightcap_fuzz_checks_captures CheckCaptures)
set(_lightcap_fuzz_checks_blobs CheckBlobs)
set(_lightcap_fuzz_checks_response CheckResponse)
set(_lightcap_fuzz_checks_handeye_points CheckHandEyePoints)
set(_lightcap_fuzz_checks_calibration CheckCalibration)
set(_lightcap_fuzz_checks_lights CheckLights)
set(_lightcap_fuzz_checks_probe_poses CheckProbePoses)
set(_lightcap_fuzz_checks_hand_eye CheckHandEye)
set(_lightcap_fuzz_checks_radiometric CheckRadiometric)
set(_lightcap_fuzz_checks_serve_json CheckServeJson)
set(_lightcap_fuzz_checks_control CheckControlRequest)
set(_lightcap_fuzz_checks_image CheckImage)
set(_lightcap_fuzz_checks_blob_pixels CheckBlobPixels)
set(_lightcap_fuzz_checks_scenario CheckScenario)
set(_lightcap_fuzz_checks_edge_config CheckEdgeConfig)
set(_lightcap_fuzz_checks_multiview CheckMultiview)

if(NOT LIGHTCAP_FUZZ)
  lightcap_add_test(fuzz_reader_contract_test
    SOURCES reader_contract_test.cc contract_common.cc contract_host.cc contract_sim.cc contract_edge.cc
    DEPS lightcap::host_files lightcap::sim lightcap::edge lightcap::common)
  return()
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LIGHTCAP_FUZZ needs clang (libFuzzer): use scripts/fuzz.sh, or -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "LIGHTCAP_FUZZ without -fsanitize=fuzzer-no-link in CMAKE_CXX_FLAGS: the libraries are not "
                  "instrumented, so the fuzzers see only their own coverage (scripts/fuzz.sh sets it)")
endif()
set(_lightcap_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
function(_lightcap_fuzz_target name)
  cmake_parse_arguments(arg "" "" "SOURCES;DEPS" ${ARGN})
  lightcap_add_executable(lightcap-fuzz-${name} SOURCES ${arg_SOURCES} DEPS ${arg_DEPS})
  target_compile_options(lightcap-fuzz-${name} PRIVATE ${_lightcap_fuzz_flags})
  target_link_options(lightcap-fuzz-${name} PRIVATE ${_lightcap_fuzz_flags})
  set_target_properties(lightcap-fuzz-${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
endfunction()
foreach(target envelope record_log)
  _lightcap_fuzz_target(${target} SOURCES ${target}_fuzz.cc DEPS lightcap::common)
endforeach()

# The readers' checks, one library per layer, so a target links only its own layer.
lightcap_add_library(fuzz_contract_common SOURCES contract_common.cc PUBLIC_DEPS lightcap::common)
lightcap_add_library(fuzz_contract_host SOURCES contract_host.cc PUBLIC_DEPS lightcap::fuzz_contract_common
                     lightcap::host_files)
# The scenario and edge.yaml readers are compiled here from their own sources, not as the sim and edge libraries
# (renderers, sources, libcamera): what they call is listed beside them.
lightcap_add_library(fuzz_contract_sim
  SOURCES contract_sim.cc ${PROJECT_SOURCE_DIR}/sim/scenario_yaml.cc ${PROJECT_SOURCE_DIR}/sim/render/bracket.cc
          ${PROJECT_SOURCE_DIR}/sim/render/random.cc
  PUBLIC_DEPS lightcap::fuzz_contract_common PRIVATE_DEPS yaml-cpp)
lightcap_add_library(fuzz_contract_edge
  SOURCES contract_edge.cc ${PROJECT_SOURCE_DIR}/edge/config/edge_config.cc
  PUBLIC_DEPS lightcap::fuzz_contract_common lightcap::net PRIVATE_DEPS yaml-cpp)
foreach(reader ${_lightcap_fuzz_common_readers} ${_lightcap_fuzz_host_readers} scenario edge_config)
  if(reader IN_LIST _lightcap_fuzz_common_readers)
    set(_deps lightcap::fuzz_contract_common)
  elseif(reader IN_LIST _lightcap_fuzz_host_readers)
    set(_deps lightcap::fuzz_contract_host)
  elseif(reader STREQUAL "scenario")
    set(_deps lightcap::fuzz_contract_sim)
  else()
    set(_deps lightcap::fuzz_contract_edge)
  endif()
  _lightcap_fuzz_target(${reader} SOURCES reader_fuzz.cc DEPS ${_deps})
  target_compile_definitions(lightcap-fuzz-${reader} PRIVATE LIGHTCAP_FUZZ_CHECK=${_lightcap_fuzz_checks_${reader}})
endforeach()
# The wire decoders' seed corpora are generated (make_seeds.cc), not committed; the readers' are in corpus/.
lightcap_add_executable(lightcap-fuzz-seeds SOURCES make_seeds.cc DEPS lightcap::common)
set_target_properties(lightcap-fuzz-seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
