# Tests of common/pattern: OpenCV's real test images (asymmetric circles, chessboards, fisheye) and rendered grids.
lightcap_add_test(common_pattern_test
  SOURCES pattern_detector_test.cc
  DEPS lightcap::common opencv_imgcodecs)
