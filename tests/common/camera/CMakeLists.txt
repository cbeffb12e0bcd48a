# Unit tests of common/camera, with OpenCV's calib3d as the reference. The Jet (autodiff) tests need Ceres
# headers and so live in their own binary, built only where Ceres is found (not in the aarch64 edge build).
lightcap_add_test(common_camera_test
  SOURCES pinhole_brown_conrady_test.cc pinhole_rational_test.cc kannala_brandt_test.cc camera_model_test.cc sphere_image_test.cc
  DEPS lightcap::common opencv_calib3d)
if(TARGET Ceres::ceres)
  lightcap_add_test(common_camera_jet_test SOURCES camera_jet_test.cc DEPS lightcap::common Ceres::ceres)
endif()
