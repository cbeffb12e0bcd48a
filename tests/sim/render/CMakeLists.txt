# Tests of sim/render: the image renderers (witness frames, NV12/I420, fisheye HDR probes, HDR files, brackets).
lightcap_add_test(sim_render_test
  SOURCES random_test.cc witness_renderer_test.cc yuv_test.cc probe_renderer_test.cc bracket_test.cc
  DEPS lightcap::sim opencv_imgproc opencv_calib3d)
