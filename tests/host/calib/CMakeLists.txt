# Tests of host/calib: real single- and multi-camera data against OpenCV's references, synthetic scenes and the
# simulated studio with known truth (χ², σ consistency), degenerate inputs.
lightcap_add_test(host_calib_test
  SOURCES real_single_camera_test.cc real_multi_camera_test.cc synthetic_calibration_test.cc sim_calibration_test.cc
          degenerate_input_test.cc bundle_adjustment_test.cc calibration_report_test.cc missing_views_test.cc
  DEPS lightcap::host lightcap::sim)
