// out/rig_offset.yaml (format lightcap.rig_offset/1, docs/formats.md "Rig offset"): the T_rig_cam lightcap
// estimate refined from the lights (or kept, with the reason), its covariance and observability.
#pragma once

#include <filesystem>
#include <string>

#include "host/lights/rig_offset.h"

namespace lightcap::lights {

inline constexpr const char* kRigOffsetFile = "rig_offset.yaml";
inline constexpr const char* kRigOffsetFormat = "lightcap.rig_offset/1";

// The YAML text; every number finite (an undetermined σ is null).
std::string RigOffsetYaml(const RigOffsetResult& r, const RigOffsetPrior& prior);

// RigOffsetYaml, then replaces `path` atomically; InputError when it cannot be written.
void WriteRigOffsetFile(const RigOffsetResult& r, const RigOffsetPrior& prior, const std::filesystem::path& path);

}  // namespace lightcap::lights
