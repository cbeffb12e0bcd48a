# lightcap::common: geometry, camera models, studio description, calibration files, wire helpers, logging.
# Depends on proto/ and third-party libraries only; never on edge/, sim/ or host/ (checked at build time).
set(base_sources base/error.cc base/log.cc)
set(geometry_sources geometry/rigid3.cc geometry/rotation.cc)
set(camera_sources camera/camera_model.cc camera/kannala_brandt.cc camera/pinhole_brown_conrady.cc camera/pinhole_rational.cc camera/unproject_status.cc
    camera/sphere_image.cc)
set(studio_sources studio/studio.cc studio/studio_yaml.cc)
set(io_sources io/text_file.cc io/yaml_reader.cc io/calibration_file.cc io/filestorage_shape.cc
               io/filestorage_reader.cc)
set(wire_sources wire/envelope.cc wire/record_log.cc wire/pattern_wire.cc)
set(image_sources image/yuv.cc)
set(session_sources session/yaml_fields.cc session/session_folder.cc session/session_log.cc session/probe_files.cc session/truth.cc
    session/handeye_files.cc session/response_file.cc)
set(pattern_sources pattern/pattern_detector.cc pattern/circle_grid_detector.cc pattern/chessboard_detector.cc
    pattern/pattern_verify.cc)

lightcap_add_library(common
  SOURCES ${base_sources} ${geometry_sources} ${camera_sources} ${studio_sources} ${io_sources} ${wire_sources}
          ${session_sources} ${pattern_sources} ${image_sources}
  PUBLIC_DEPS lightcap::proto Eigen3::Eigen opencv_core opencv_imgproc opencv_features2d opencv_calib3d
  PRIVATE_DEPS yaml-cpp)
# lightcap::net: CurveZMQ key files and the ZAP handler (common/net/), shared by the edge, the host and the tests.
# The only part of common/ that needs libzmq, so a target of its own: what does not talk ZeroMQ never links it.
# cppzmq (and libzmq with it) is found for the edge or the host builds only (cmake/LightcapDependencies.cmake).
if(LIGHTCAP_BUILD_EDGE OR LIGHTCAP_BUILD_HOST OR LIGHTCAP_FUZZ)  # fuzz: edge.yaml's reader
  lightcap_add_library(net SOURCES net/curve.cc net/zap.cc PUBLIC_DEPS lightcap::common cppzmq)
endif()
