// The simulator's frame sources for lightcap-edge (edge.yaml `source.kind: synthetic`, docs/edge.md "Frame
// sources"), a library of their own (lightcap::sim_edge_sources) that depends on lightcap::edge and lightcap::sim:
// the edge defines the FrameSource interface and a registry (edge/source/source_registry.h) and never includes
// sim/; this library registers into it. Linked into the native lightcap-edge and the tests that need it, never into
// the edge-only/aarch64 build.
//
//   lightcap::sim::RegisterEdgeSources();  // once, before OpenFrameSource(config) with kind synthetic
#pragma once

#include <memory>
#include <string>

#include "edge/source/frame_source.h"

namespace lightcap::sim {

// Registers kind synthetic into the edge's registry (OpenSyntheticSource below). Idempotent, thread-safe; throws
// std::logic_error only if another factory holds the kind already (a program that links two of them: a bug).
void RegisterEdgeSources();

// The factory registered for synthetic: level images → MakeSyntheticImageSource, features → the features source.
std::unique_ptr<edge::FrameSource> OpenSyntheticSource(const edge::SourceConfig& config, std::string* why);

// synthetic_source.cc: one witness camera of a simulator scenario, rendered (source.level: images).
std::unique_ptr<edge::FrameSource> MakeSyntheticImageSource(const edge::SourceConfig& config, std::string* why);
// synthetic_features_source.cc: one unit's FeatureFrames of a simulated scenario, paced (source.level: features).
std::unique_ptr<edge::FrameSource> MakeSyntheticFeaturesSource(const edge::SourceConfig& config, std::string* why);

}  // namespace lightcap::sim
