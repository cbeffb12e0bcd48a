# lightcap::edge and lightcap-edge: frame sources, detectors, publisher for one witness camera unit.
# Only common/ and proto/ code: an edge build never needs Ceres or libgphoto2, and edge/ never includes sim/. The
# synthetic source is the simulator's (sim/edge_sources, lightcap::sim_edge_sources): it registers into the edge's
# source registry (source/source_registry.h) and is linked into lightcap-edge only with LIGHTCAP_BUILD_SIM.
set(edge_source_sources source/frame.cc source/frame_source.cc source/source_registry.cc source/libcamera_source.cc
    source/v4l2_source.cc source/replay_source.cc source/pattern_source.cc source/y4m_reader.cc)
lightcap_add_library(edge
  SOURCES ${edge_source_sources} config/edge_config.cc net/publisher.cc daemon/unit.cc daemon/processor_factory.cc
          daemon/detector_processor.cc daemon/ready_features_processor.cc
  PUBLIC_DEPS lightcap::common cppzmq opencv_imgproc
  PRIVATE_DEPS lightcap::net PkgConfig::LIBCAMERA yaml-cpp opencv_imgcodecs opencv_videoio)
# detect/: the marker detector (the hot path, docs/edge.md "Marker detector") and the pattern detector's wrapper.
target_sources(lightcap_edge PRIVATE detect/frame_view.cc detect/chroma_table.cc detect/marker_detector.cc
                                     detect/edge_pattern_detector.cc)
lightcap_add_executable(lightcap-edge SOURCES daemon/main.cc DEPS lightcap::edge lightcap::net)  # net: --make-keys
# RegisterLinkedFrameSources() (daemon/linked_sources.h): the simulator's sources in a native build (the target is
# defined by sim/edge_sources/CMakeLists.txt, added after this folder), none in the edge-only/aarch64 build.
if(LIGHTCAP_BUILD_SIM)
  target_link_libraries(lightcap-edge PRIVATE lightcap_sim_edge_sources)
else()
  target_sources(lightcap-edge PRIVATE daemon/no_linked_sources.cc)
endif()
# install rules and `cpack -G DEB` → lightcap-edge_<version>_<arch>.deb (binary, systemd unit, example config).
include(packaging/packaging.cmake)
