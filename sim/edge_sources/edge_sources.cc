// Registration of the simulator's frame sources into the edge's registry (edge_sources.h), and the definition of
// edge::RegisterLinkedFrameSources() that a lightcap-edge linked with this library gets (edge/daemon/linked_sources.h).
#include "sim/edge_sources/edge_sources.h"

#include <stdexcept>

#include "edge/daemon/linked_sources.h"
#include "edge/source/source_registry.h"

namespace lightcap::sim {

std::unique_ptr<edge::FrameSource> OpenSyntheticSource(const edge::SourceConfig& config, std::string* why) {
  return config.level == edge::SourceLevel::kFeatures ? MakeSyntheticFeaturesSource(config, why)
                                                      : MakeSyntheticImageSource(config, why);
}

void RegisterEdgeSources() {
  std::string why;
  if (!edge::RegisterFrameSource(edge::SourceKind::kSynthetic, &OpenSyntheticSource, &why)) {
    throw std::logic_error("sim::RegisterEdgeSources: " + why);
  }
}

}  // namespace lightcap::sim

namespace lightcap::edge {

void RegisterLinkedFrameSources() { sim::RegisterEdgeSources(); }

}  // namespace lightcap::edge
