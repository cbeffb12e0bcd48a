// ReadyFeaturesProcessor: the source's FeatureFrame, mode-gated (see the header).
#include "edge/daemon/ready_features_processor.h"

#include <algorithm>

namespace lightcap::edge {

bool ReadyFeaturesProcessor::Process(const Frame& frame, const ProcessorSettings& settings, v1::FeatureFrame* out,
                                     std::string* why) {
  if (!frame.features) {
    *why = "the frame carries pixels, not ready features (processor ready_features needs source.level: features)";
    return false;
  }
  *out = *frame.features;
  const uint32_t every_nth = std::max<uint32_t>(1, settings.pattern_every_nth_frame);
  if (settings.mode == v1::MODE_TRACKING && out->frame_index() % every_nth != 0) out->clear_pattern();
  return true;
}

}  // namespace lightcap::edge
