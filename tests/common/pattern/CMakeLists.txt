# Tests of common/pattern: OpenCV's real test images (asymmetric circles, chessboards, fisheye) and rendered grids;
# the appearance checks on real photos of the other pattern kind and on textured studio images.
lightcap_add_test(common_pattern_test
  SOURCES pattern_detector_test.cc pattern_verify_test.cc
  DEPS lightcap::common opencv_imgcodecs)
