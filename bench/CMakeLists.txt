# Google Benchmark programs; each compares against a baseline run in the same binary (docs/performance.md).
foreach(area common edge host sim)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()
