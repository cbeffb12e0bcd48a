// The detectors of edge/detect/ as the unit's FrameProcessor (edge.yaml `processor: detector`): rig markers on
// every frame in calibration and tracking mode, the calibration pattern on every Nth frame in calibration mode.
#pragma once

#include <memory>
#include <string>

#include "edge/config/edge_config.h"
#include "edge/source/frame.h"

namespace lightcap::edge {

// Reads the studio description (config.detector.studio: the rig's colour classes and the pattern) and builds the
// detectors. nullptr + *why (one line naming the file/field) when that fails.
[[nodiscard]] std::unique_ptr<FrameProcessor> MakeDetectorProcessor(const EdgeConfig& config, std::string* why);

}  // namespace lightcap::edge
