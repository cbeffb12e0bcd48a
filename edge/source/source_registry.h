// The registry of frame sources that live outside edge/: a factory per edge.yaml `source.kind`, registered
// explicitly at start-up (docs/edge.md "Frame sources"). edge/ never includes sim/; the simulator brings its own
// sources instead and registers them here, so the dependency runs from sim to edge only.
//
//   // sim/edge_sources/edge_sources.cc (lightcap::sim_edge_sources, native builds with LIGHTCAP_BUILD_SIM):
//   RegisterFrameSource(SourceKind::kSynthetic, &OpenSyntheticSource, &why);
//   // then OpenFrameSource(config) with kind synthetic calls OpenSyntheticSource(config, why).
//
// The edge's own kinds (libcamera, v4l2, files, pattern) are built in and cannot be registered. An edge.yaml whose
// kind nobody registered is refused by OpenFrameSource with one line naming source.kind and AvailableSourceKinds().
// Registration is explicit (a function the program's main and the tests call), never a static initialiser: a
// registrar object in a static library is dropped by the linker when nothing refers to its object file.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "edge/source/frame_source.h"

namespace lightcap::edge {

// Creates the source `config` asks for (not yet started); nullptr + *why (one line) when a parameter is unusable.
using FrameSourceFactory = std::unique_ptr<FrameSource> (*)(const SourceConfig& config, std::string* why);

// Registers `factory` for `kind`; thread-safe. Registering the same factory again is a no-op (true). False + *why
// for a built-in kind, a null factory, or a kind another factory already has.
[[nodiscard]] bool RegisterFrameSource(SourceKind kind, FrameSourceFactory factory, std::string* why);

// The factory registered for `kind`, or nullptr (built-in kinds: always nullptr).
FrameSourceFactory RegisteredFrameSource(SourceKind kind);

// The kinds this process can open (SourceKindName): the built-in ones, then the registered ones, in SourceKind order.
std::vector<std::string> AvailableSourceKinds();
bool HasSourceKind(SourceKind kind);

// The one line OpenFrameSource gives for a kind nobody registered, naming the field and the kinds this build has:
//   source.kind: 'synthetic' is not in this build (this build has: libcamera, v4l2, files, pattern); ...
std::string UnavailableSourceKindMessage(SourceKind kind);

}  // namespace lightcap::edge
