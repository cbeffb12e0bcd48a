# Installs lightcap-edge, its systemd unit and its config, and packs them as one .deb with CPack:
#   cmake --build <build> --target lightcap-edge && (cd <build> && cpack -G DEB)
#   → lightcap-edge_<version>_<arch>.deb, arch = arm64 (aarch64 build) or amd64 (native). docs/edge.md ".deb".
install(TARGETS lightcap-edge RUNTIME DESTINATION bin COMPONENT edge)
install(FILES "${CMAKE_CURRENT_LIST_DIR}/lightcap-edge.service" DESTINATION /lib/systemd/system COMPONENT edge)
install(FILES "${CMAKE_CURRENT_LIST_DIR}/edge.yaml.example" DESTINATION /etc/lightcap RENAME edge.yaml COMPONENT edge)
install(FILES "${CMAKE_CURRENT_LIST_DIR}/edge.yaml.example" "${PROJECT_SOURCE_DIR}/docs/edge.md"
        DESTINATION share/doc/lightcap-edge COMPONENT edge)

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(_lightcap_deb_arch arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set(_lightcap_deb_arch amd64)
else()
  set(_lightcap_deb_arch "${CMAKE_SYSTEM_PROCESSOR}")
endif()
set(LIGHTCAP_DEB_ARCH "${_lightcap_deb_arch}" CACHE INTERNAL "Debian architecture of the lightcap-edge .deb")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME lightcap-edge)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_CONTACT "lightcap maintainers <lightcap@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "lightcap edge unit: witness camera capture, marker detection, streaming")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # the RelWithDebInfo binary without its debug info
set(CPACK_COMPONENTS_ALL edge)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_GROUPING ALL_COMPONENTS_IN_ONE)
set(CPACK_DEBIAN_PACKAGE_NAME lightcap-edge)
set(CPACK_DEBIAN_FILE_NAME "lightcap-edge_${PROJECT_VERSION}_${_lightcap_deb_arch}.deb")
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE "${_lightcap_deb_arch}")
set(CPACK_DEBIAN_PACKAGE_SECTION video)
# Debian 12's runtime libraries (explicit: dpkg-shlibdeps does not work for a cross build without a full sysroot).
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libzmq5 (>= 4.3), libprotobuf32, libyaml-cpp0.7, libcamera0.0.3, libopencv-core406, libopencv-imgproc406, libopencv-imgcodecs406, libopencv-videoio406, libopencv-calib3d406, libopencv-features2d406, adduser")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${CMAKE_CURRENT_LIST_DIR}/debian/postinst;${CMAKE_CURRENT_LIST_DIR}/debian/prerm;${CMAKE_CURRENT_LIST_DIR}/debian/postrm;${CMAKE_CURRENT_LIST_DIR}/debian/conffiles")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
