// Processor selection: frame_info (no detector) or detector (edge/detect/ markers and pattern).
#include "edge/daemon/processor_factory.h"

#include "edge/daemon/detector_processor.h"

namespace lightcap::edge {

std::unique_ptr<FrameProcessor> MakeFrameProcessor(const EdgeConfig& config, std::string* why) {
  if (config.processor == "frame_info") return std::make_unique<FrameInfoProcessor>();
  if (config.processor == "detector") return MakeDetectorProcessor(config, why);
  *why = config.file + ": processor: '" + config.processor + "' is not in this build (known: frame_info, detector)";
  return nullptr;
}

}  // namespace lightcap::edge
