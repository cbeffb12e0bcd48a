# lightcap: measures the lights of a studio from witness cameras and a fisheye light probe.
cmake_minimum_required(VERSION 3.22)
project(lightcap VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Studio light capture: multi-camera calibration, probe registration, light estimation")

option(LIGHTCAP_BUILD_EDGE "Build the edge daemon (lightcap-edge) and its library" ON)
option(LIGHTCAP_BUILD_HOST "Build the host library and the lightcap CLI (needs Ceres, libgphoto2)" ON)
option(LIGHTCAP_BUILD_SIM "Build the studio simulator library" ON)
option(LIGHTCAP_BUILD_TESTS "Build the GoogleTest unit and end-to-end tests" ON)
option(LIGHTCAP_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(LIGHTCAP_WERROR "Treat compiler warnings as errors" OFF)
option(LIGHTCAP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

if(LIGHTCAP_BUILD_HOST AND NOT LIGHTCAP_BUILD_SIM)
  message(FATAL_ERROR "LIGHTCAP_BUILD_HOST needs LIGHTCAP_BUILD_SIM=ON (the host CLI runs the simulator)")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(LightcapHelpers)
include(LightcapDependencies)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(LIGHTCAP_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Layering: edge/, common/ and sim/ must never include host/ (DESIGN §4).
include(LightcapLayering)

add_subdirectory(proto)
add_subdirectory(common)
if(LIGHTCAP_BUILD_SIM)
  add_subdirectory(sim)
endif()
if(LIGHTCAP_BUILD_EDGE)
  add_subdirectory(edge)
endif()
if(LIGHTCAP_BUILD_EDGE AND LIGHTCAP_BUILD_SIM)  # the simulator's frame sources for the edge: needs both
  add_subdirectory(sim/edge_sources)
endif()
if(LIGHTCAP_BUILD_HOST OR LIGHTCAP_FUZZ)  # a fuzz tree: only lightcap::host_files (the readers, no Ceres)
  add_subdirectory(host)
endif()
if(LIGHTCAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(LIGHTCAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LIGHTCAP_FUZZ)  # scripts/fuzz.sh: with every LIGHTCAP_BUILD_* OFF, a tree of proto + common + the fuzz targets
  add_subdirectory(tests/fuzz)
endif()

message(STATUS "lightcap ${PROJECT_VERSION}: edge=${LIGHTCAP_BUILD_EDGE} host=${LIGHTCAP_BUILD_HOST} "
               "sim=${LIGHTCAP_BUILD_SIM} tests=${LIGHTCAP_BUILD_TESTS} bench=${LIGHTCAP_BUILD_BENCH}")
