// The FrameProcessor an edge.yaml asks for (`processor:`); the one place where detectors are wired in.
#pragma once

#include <memory>
#include <string>

#include "edge/config/edge_config.h"
#include "edge/source/frame.h"

namespace lightcap::edge {

// nullptr + *why (one line naming edge.yaml's processor field) when the processor is not in this build.
// source.kind synthetic with level features: the pass-through ReadyFeaturesProcessor (processor must be frame_info).
[[nodiscard]] std::unique_ptr<FrameProcessor> MakeFrameProcessor(const EdgeConfig& config, std::string* why);

}  // namespace lightcap::edge
