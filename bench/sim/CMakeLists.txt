# Benchmarks of lightcap::sim, each against a memory-bandwidth baseline in the same binary.
lightcap_add_bench(sim_render_bench SOURCES render_bench.cc DEPS lightcap::sim)
