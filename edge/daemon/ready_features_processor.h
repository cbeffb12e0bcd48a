// The processor for sources that supply ready features (synthetic, level features): no detector, the source's
// FeatureFrame passes through, gated by the host's mode like the detectors' output (docs/edge.md "Frame sources").
//
// Calibration mode: the FeatureFrame as the source made it. Tracking mode: its markers, and its pattern only on
// frames whose frame_index is a multiple of pattern_every_nth_frame (EdgePatternDetector::Due's rule). Idle mode
// never reaches a processor (the pipeline counts the frame as captured and publishes nothing).
#pragma once

#include <string>

#include "edge/source/frame.h"

namespace lightcap::edge {

class ReadyFeaturesProcessor final : public FrameProcessor {
 public:
  // False + *why for a frame without Frame::features (a source that delivers pixels).
  bool Process(const Frame& frame, const ProcessorSettings& settings, v1::FeatureFrame* out, std::string* why) override;
  const char* name() const override { return "ready_features"; }
};

}  // namespace lightcap::edge
