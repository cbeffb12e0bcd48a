# Benchmarks of lightcap::edge, each against its baselines in the same binary (docs/performance.md).
lightcap_add_bench(edge_detect_bench
  SOURCES detect_bench.cc ${PROJECT_SOURCE_DIR}/tests/edge/detect_synthetic.cc
  DEPS lightcap::edge opencv_imgproc)
