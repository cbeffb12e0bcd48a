# Tests of host/, one binary per concept folder.
foreach(area calib register cli export probe report serve render_check import)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/lights/CMakeLists.txt")
  add_subdirectory(lights)
endif()
