# lightcap::host and the lightcap CLI: ingest, calibration, registration, probe, lights, export.
lightcap_find(nlohmann_json DEBIAN nlohmann-json3-dev)
# lightcap::host_files: the host's readers of files, images and control requests, and nothing that needs Ceres, so
# that the fuzz targets reach them without compiling the solvers (a LIGHTCAP_FUZZ tree builds only this of host/;
# docs/fuzzing.md). lightcap::host links it.
lightcap_add_library(host_files
  SOURCES lights/lights_file_reader.cc lights/probe_views.cc lights/radiometric.cc lights/blob_detector.cc
          probe/probe_image.cc
          register/hand_eye_file.cc serve/control_request.cc serve/control_client.cc import/session_import.cc
  PUBLIC_DEPS lightcap::common opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp cppzmq)
if(NOT LIGHTCAP_BUILD_HOST)
  return()
endif()
lightcap_find(CLI11 DEBIAN libcli11-dev)
set(calib_sources calib/calibration_data.cc calib/bundle_adjustment.cc calib/intrinsics_init.cc
                  calib/image_observations.cc calib/extrinsics_init.cc calib/calibrator.cc
                  calib/calibration_model.cc calib/synthetic_scene.cc calib/session_input.cc
                  calib/calibration_report.cc)
# lightcap::host_solve: the estimation machinery under calib, register and lights (pose manifold and blocks, the
# reprojection cost, solver and covariance presets, Ceres' log level); it includes nothing else of host/.
lightcap_add_library(host_solve
  SOURCES solve/pose_manifold.cc solve/pose_conversion.cc solve/solver_options.cc
  PUBLIC_DEPS lightcap::common Ceres::ceres)
set(register_sources register/rig_registration.cc register/rig_association.cc register/rig_triangulation.cc
                     register/rig_pose.cc register/rig_checks.cc register/rig_geometry.cc register/rig_costs.cc
                     register/marker_log.cc register/probe_registration.cc register/hand_eye.cc
                     register/hand_eye_input.cc register/hand_eye_pnp.cc
                     register/still_window.cc register/sphere_centroid.cc)
set(report_sources report/plot.cc)
list(APPEND report_sources report/floor_illuminance.cc report/report_inputs.cc report/report_plots.cc
                           report/light_report.cc)
set(lights_sources lights/probe_rays.cc lights/light_triangulation.cc lights/blob_matching.cc
                   lights/falloff_fit.cc lights/light_estimator.cc lights/lights_file.cc lights/light_compare.cc
                   lights/synthetic_lights.cc lights/rig_offset.cc lights/rig_offset_file.cc)
lightcap_find(TinyGLTF DEBIAN libtinygltf-dev)
set(export_sources export/spot_cone.cc export/export_scene.cc export/gltf_writer.cc export/usd_writer.cc
                   export/ies_writer.cc export/json_writer.cc)
set(render_check_sources render_check/blender_lights.cc render_check/render_check.cc
                         render_check/render_check_analysis.cc)
set(probe_sources probe/hdr_merge.cc)
list(APPEND probe_sources probe/gphoto_camera.cc probe/probe_capture.cc probe/response_recovery.cc)
lightcap_find(OpenCV DEBIAN libopencv-dev COMPONENTS photo)  # cv::createCalibrateDebevec
set(serve_sources serve/ingest.cc serve/status.cc serve/server.cc)
lightcap_find(OpenCV DEBIAN libopencv-dev COMPONENTS videoio)  # lightcap import: video files (FFmpeg backend)
set(import_sources import/video_import.cc)
lightcap_add_library(host
  SOURCES ${calib_sources} ${register_sources} ${report_sources} ${lights_sources} ${export_sources} ${probe_sources}
          ${serve_sources} ${render_check_sources} ${import_sources}
  PUBLIC_DEPS lightcap::common lightcap::host_files lightcap::host_solve Ceres::ceres opencv_calib3d opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp cppzmq lightcap::net)
lightcap_add_executable(lightcap
  SOURCES cli/main.cc cli/version_command.cc cli/check_command.cc cli/log_command.cc cli/simulate_command.cc
          cli/calibrate_command.cc cli/intrinsics_command.cc cli/register_command.cc cli/progress_line.cc
  DEPS lightcap::host lightcap::common lightcap::sim CLI11::CLI11)
target_sources(lightcap PRIVATE cli/handeye_command.cc)
target_sources(lightcap PRIVATE cli/estimate_command.cc cli/compare_command.cc cli/lights_inputs.cc
                                cli/radiometric_command.cc)
target_sources(lightcap PRIVATE cli/blobs_command.cc cli/export_command.cc)
target_sources(lightcap PRIVATE cli/report_command.cc cli/run_command.cc)
target_sources(lightcap PRIVATE cli/serve_command.cc cli/child_process.cc cli/demo_command.cc cli/replay_command.cc)
target_link_libraries(lightcap PRIVATE lightcap::net)  # demo: the CURVE keypairs
target_link_libraries(lightcap_host PRIVATE PkgConfig::GPHOTO2 opencv_photo opencv_videoio)  # probe; import videos
target_sources(lightcap PRIVATE cli/probe_command.cc)
target_sources(lightcap PRIVATE cli/import_command.cc cli/pattern_option.cc)
target_sources(lightcap PRIVATE cli/render_check_command.cc)
# The Python that lightcap render-check runs inside Blender: beside the binary in the build tree
# (FindRenderCheckScript), the source tree's copy as the last resort.
set_property(SOURCE render_check/render_check.cc APPEND PROPERTY COMPILE_DEFINITIONS  # this file only: the others
  LIGHTCAP_RENDER_CHECK_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/render_check/render_check.py")  # keep their ccache hits
add_custom_command(TARGET lightcap POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different "${CMAKE_CURRENT_SOURCE_DIR}/render_check/render_check.py"
          "$<TARGET_FILE_DIR:lightcap>/render_check.py")
