# libFuzzer targets (LIGHTCAP_FUZZ=ON, clang; scripts/fuzz.sh builds and runs them, docs/wire.md "Fuzzing"):
# wire::DecodeEnvelope and the session-log reader. scripts/fuzz.sh instruments proto and common too
# (CMAKE_CXX_FLAGS -fsanitize=fuzzer-no-link,address,undefined), so coverage reaches into the code under test.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LIGHTCAP_FUZZ needs clang (libFuzzer): use scripts/fuzz.sh, or -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "LIGHTCAP_FUZZ without -fsanitize=fuzzer-no-link in CMAKE_CXX_FLAGS: the libraries are not "
                  "instrumented, so the fuzzers see only their own coverage (scripts/fuzz.sh sets it)")
endif()
set(_lightcap_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
foreach(target envelope record_log)
  lightcap_add_executable(lightcap-fuzz-${target} SOURCES ${target}_fuzz.cc DEPS lightcap::common)
  target_compile_options(lightcap-fuzz-${target} PRIVATE ${_lightcap_fuzz_flags})
  target_link_options(lightcap-fuzz-${target} PRIVATE ${_lightcap_fuzz_flags})
  set_target_properties(lightcap-fuzz-${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
endforeach()
# The seed corpora are generated, not committed.
lightcap_add_executable(lightcap-fuzz-seeds SOURCES make_seeds.cc DEPS lightcap::common)
set_target_properties(lightcap-fuzz-seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
