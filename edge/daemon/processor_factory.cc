// Processor selection: frame_info (no detector) or detector (edge/detect/ markers and pattern); a source that
// supplies ready features (synthetic, level features) gets the pass-through ReadyFeaturesProcessor.
#include "edge/daemon/processor_factory.h"

#include "edge/daemon/detector_processor.h"
#include "edge/daemon/ready_features_processor.h"

namespace lightcap::edge {

std::unique_ptr<FrameProcessor> MakeFrameProcessor(const EdgeConfig& config, std::string* why) {
  if (config.source.kind == SourceKind::kSynthetic && config.source.level == SourceLevel::kFeatures) {
    if (config.processor != "frame_info") {  // edge.yaml refuses this already; a config built in code may not
      *why = config.file + ": processor: '" + config.processor + "' cannot run on source.level features";
      return nullptr;
    }
    return std::make_unique<ReadyFeaturesProcessor>();
  }
  if (config.processor == "frame_info") return std::make_unique<FrameInfoProcessor>();
  if (config.processor == "detector") return MakeDetectorProcessor(config, why);
  *why = config.file + ": processor: '" + config.processor + "' is not in this build (known: frame_info, detector)";
  return nullptr;
}

}  // namespace lightcap::edge
