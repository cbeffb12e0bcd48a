# lightcap::sim_edge_sources: the simulator's frame sources for lightcap-edge (edge.yaml source.kind synthetic),
# registered into the edge's source registry by sim::RegisterEdgeSources() (edge_sources.h). The dependency runs
# sim → edge only: edge/ never includes sim/. Linked into the native lightcap-edge (edge/CMakeLists.txt) and the
# tests that open a synthetic source; never into the edge-only/aarch64 build (LIGHTCAP_BUILD_SIM=OFF).
lightcap_add_library(sim_edge_sources
  SOURCES edge_sources.cc synthetic_source.cc synthetic_features_source.cc
  PUBLIC_DEPS lightcap::edge lightcap::sim
  PRIVATE_DEPS opencv_imgproc)
