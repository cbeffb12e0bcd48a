# Tests of common/io: the strict YAML reader (uses yaml-cpp directly) and the OpenCV FileStorage calibration files.
lightcap_add_test(common_io_test
  SOURCES yaml_reader_test.cc calibration_file_test.cc
  DEPS lightcap::common yaml-cpp opencv_calib3d)
