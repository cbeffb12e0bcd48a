// The frame sources linked into this lightcap-edge from outside edge/ (edge/source/source_registry.h).
//
// main() calls RegisterLinkedFrameSources() once, before it opens the source. Which definition the program has is
// chosen when it is linked (edge/CMakeLists.txt), not by an #ifdef here: edge/ never includes sim/.
//   - edge/daemon/no_linked_sources.cc: none (the edge-only build, LIGHTCAP_BUILD_SIM=OFF: aarch64, a unit);
//   - sim/edge_sources/edge_sources.cc: the simulator's synthetic source (native builds, LIGHTCAP_BUILD_SIM=ON).
// The call names the symbol, so the linker keeps the object that defines it even from a static library.
#pragma once

namespace lightcap::edge {

void RegisterLinkedFrameSources();

}  // namespace lightcap::edge
