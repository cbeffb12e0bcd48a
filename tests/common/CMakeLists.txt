# Unit tests of common/, one binary per concept folder.
foreach(area base geometry camera studio io wire pattern session)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()
if(TARGET lightcap_net)  # CURVE keys and ZAP: only in builds with the edge or the host (libzmq)
  add_subdirectory(net)
endif()
