# lightcap::edge and lightcap-edge: frame sources, detectors, publisher for one witness camera unit.
# Only common/ and proto/ code: an edge build never needs Ceres or libgphoto2.
lightcap_add_library(edge
  SOURCES source/libcamera_source.cc
  PUBLIC_DEPS lightcap::common cppzmq
  PRIVATE_DEPS PkgConfig::LIBCAMERA)
lightcap_add_executable(lightcap-edge SOURCES daemon/main.cc DEPS lightcap::edge)
