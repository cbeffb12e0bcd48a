# Benchmarks of lightcap::host, each against its OpenCV baseline in the same binary (docs/performance.md).
lightcap_add_bench(calib_bench SOURCES calib_bench.cc DEPS lightcap::host)
lightcap_add_bench(register_bench SOURCES register_bench.cc DEPS lightcap::host)
lightcap_add_bench(lights_bench SOURCES lights_bench.cc DEPS lightcap::host)
lightcap_add_bench(ingest_bench SOURCES ingest_bench.cc DEPS lightcap::host cppzmq)
