# Helper functions for lightcap's libraries, executables and tests; only target_* commands inside.
include_guard(GLOBAL)

find_program(LIGHTCAP_CCACHE ccache)
if(LIGHTCAP_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${LIGHTCAP_CCACHE}")
endif()

# Compile settings every lightcap target shares.
function(lightcap_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_definitions(${target} PRIVATE LIGHTCAP_VERSION="${PROJECT_VERSION}")
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter)
  # No fused multiply-add contraction: aarch64 (which has FMA) then computes bit for bit what x86-64 does, so the
  # edge's results, the simulator's byte-identical output and the exact-arithmetic tests agree across machines.
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  if(LIGHTCAP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# lightcap_add_library(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates lightcap_<name> with the alias lightcap::<name>; includes start at the repository root.
function(lightcap_add_library name)
  cmake_parse_arguments(arg "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(lightcap_${name} STATIC ${arg_SOURCES})
  add_library(lightcap::${name} ALIAS lightcap_${name})
  lightcap_target_defaults(lightcap_${name})
  target_include_directories(lightcap_${name} PUBLIC
                             $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}>)
  target_link_libraries(lightcap_${name} PUBLIC ${arg_PUBLIC_DEPS} PRIVATE ${arg_PRIVATE_DEPS})
  if(TARGET lightcap_layering_check)
    add_dependencies(lightcap_${name} lightcap_layering_check)
  endif()
endfunction()

# lightcap_add_executable(<name> SOURCES ... DEPS ...)
function(lightcap_add_executable name)
  cmake_parse_arguments(arg "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  lightcap_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${arg_DEPS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
endfunction()

# lightcap_add_test(<name> SOURCES ... DEPS ... [LABELS ...])
# One GoogleTest binary; every TEST is a ctest case (discovered after build, run through the cross emulator
# when cross-compiling). Tests find the shared real data through LIGHTCAP_DATA_DIR (default ../shared/data).
function(lightcap_add_test name)
  cmake_parse_arguments(arg "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  lightcap_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${arg_DEPS} lightcap::testing GTest::gtest_main GTest::gmock)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/tests")
  # One label per test: gtest_discover_tests writes PROPERTIES unquoted, so a list "unit;soak" would become
  # "LABELS unit soak" (soak a property name, not a label) and `ctest -L soak` would find nothing.
  set(label unit)
  if(arg_LABELS)
    list(LENGTH arg_LABELS n)
    if(n GREATER 1)
      message(FATAL_ERROR "lightcap_add_test(${name}): one label only (got ${arg_LABELS})")
    endif()
    set(label ${arg_LABELS})
  endif()
  gtest_discover_tests(${name}
                       WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                       PROPERTIES LABELS "${label}" ENVIRONMENT "LIGHTCAP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                       DISCOVERY_TIMEOUT 60)
endfunction()

# lightcap_add_bench(<name> SOURCES ... DEPS ...)
function(lightcap_add_bench name)
  cmake_parse_arguments(arg "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  lightcap_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${arg_DEPS} benchmark::benchmark_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
endfunction()
