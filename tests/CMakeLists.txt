# Tests: unit tests mirror the source folders; e2e/ runs simulated studios; fuzz/ holds fuzz targets.
lightcap_add_library(testing SOURCES testing/test_support.cc PUBLIC_DEPS lightcap::common GTest::gtest)
target_compile_definitions(lightcap_testing PRIVATE LIGHTCAP_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
add_subdirectory(common)
if(LIGHTCAP_BUILD_EDGE AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/edge/CMakeLists.txt")
  add_subdirectory(edge)
endif()
if(LIGHTCAP_BUILD_SIM AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt")
  add_subdirectory(sim)
endif()
if(LIGHTCAP_BUILD_HOST AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/host/CMakeLists.txt")
  add_subdirectory(host)
endif()
if(LIGHTCAP_BUILD_HOST AND LIGHTCAP_BUILD_SIM AND LIGHTCAP_BUILD_EDGE)
  add_subdirectory(e2e)
  if(NOT LIGHTCAP_FUZZ)
    add_subdirectory(fuzz)  # the readers' contract over the committed fuzz seeds (the fuzz targets: LIGHTCAP_FUZZ)
  endif()
endif()
# The layering check as a test too, so that ctest reports it by name.
add_test(NAME layering.edge_common_sim_never_include_host
         COMMAND "${CMAKE_COMMAND}" -DLIGHTCAP_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P "${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake")
# ...and the check itself: it fails on a fixture tree of forbidden includes (edge/ → sim/ among them), naming each
# file, and passes on the real tree (tests/layering/check_layering_test.cmake).
add_test(NAME layering.forbidden_include_fails_the_check
         COMMAND "${CMAKE_COMMAND}" -DLIGHTCAP_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering_test.cmake")
