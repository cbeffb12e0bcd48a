// The registry of frame sources from outside edge/ (source_registry.h): one factory slot per SourceKind.
#include "edge/source/source_registry.h"

#include <array>
#include <mutex>

namespace lightcap::edge {
namespace {

constexpr SourceKind kAllKinds[] = {SourceKind::kLibcamera, SourceKind::kV4l2, SourceKind::kFiles,
                                    SourceKind::kSynthetic, SourceKind::kPattern};

bool IsBuiltIn(SourceKind kind) { return kind != SourceKind::kSynthetic; }

struct Registry {
  std::mutex mutex;
  std::array<FrameSourceFactory, std::size(kAllKinds)> factories{};
};

Registry& TheRegistry() {
  static Registry registry;
  return registry;
}

}  // namespace

bool RegisterFrameSource(SourceKind kind, FrameSourceFactory factory, std::string* why) {
  const std::string name = SourceKindName(kind);
  if (IsBuiltIn(kind)) {
    *why = "source kind '" + name + "' is built into the edge and cannot be registered";
    return false;
  }
  if (factory == nullptr) {
    *why = "source kind '" + name + "': no factory given";
    return false;
  }
  Registry& registry = TheRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  FrameSourceFactory& slot = registry.factories[static_cast<size_t>(kind)];
  if (slot != nullptr && slot != factory) {
    *why = "source kind '" + name + "' is already registered with another factory";
    return false;
  }
  slot = factory;
  return true;
}

FrameSourceFactory RegisteredFrameSource(SourceKind kind) {
  Registry& registry = TheRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  return registry.factories[static_cast<size_t>(kind)];
}

bool HasSourceKind(SourceKind kind) { return IsBuiltIn(kind) || RegisteredFrameSource(kind) != nullptr; }

std::vector<std::string> AvailableSourceKinds() {
  std::vector<std::string> kinds;
  for (SourceKind kind : kAllKinds) {
    if (IsBuiltIn(kind)) kinds.emplace_back(SourceKindName(kind));
  }
  for (SourceKind kind : kAllKinds) {
    if (!IsBuiltIn(kind) && RegisteredFrameSource(kind) != nullptr) kinds.emplace_back(SourceKindName(kind));
  }
  return kinds;
}

std::string UnavailableSourceKindMessage(SourceKind kind) {
  std::string kinds;
  for (const std::string& k : AvailableSourceKinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  std::string text =
      std::string("source.kind: '") + SourceKindName(kind) + "' is not in this build (this build has: " + kinds + ")";
  if (kind == SourceKind::kSynthetic) {
    text +=
        "; 'synthetic' is the simulator's (sim/edge_sources), linked only into native builds with "
        "LIGHTCAP_BUILD_SIM=ON";
  }
  return text;
}

}  // namespace lightcap::edge
