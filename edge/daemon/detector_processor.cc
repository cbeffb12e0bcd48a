// DetectorProcessor: MarkerDetector + EdgePatternDetector behind FrameProcessor (see detector_processor.h).
#include "edge/daemon/detector_processor.h"

#include <optional>
#include <vector>

#include "common/base/error.h"
#include "common/studio/studio_yaml.h"
#include "common/wire/pattern_wire.h"
#include "edge/detect/edge_pattern_detector.h"
#include "edge/detect/frame_view.h"
#include "edge/detect/marker_detector.h"

namespace lightcap::edge {
namespace {

class DetectorProcessor final : public FrameProcessor {
 public:
  DetectorProcessor(std::vector<MarkerColorClass> classes, MarkerDetector markers, const CalibrationPattern& pattern)
      : classes_(std::move(classes)), markers_(std::move(markers)), pattern_detector_(pattern, {}), pattern_(pattern) {}

  bool Process(const Frame& frame, const ProcessorSettings& settings, v1::FeatureFrame* out,
               std::string* why) override {
    FillFrameInfo(frame, out);
    FrameView view;
    view.format = frame.format;
    view.width = frame.width;
    view.height = frame.height;
    view.siting = frame.chroma_siting;
    for (int i = 0; i < frame.num_planes(); ++i) {
      const FramePlane p = frame.plane(i);
      view.plane[i] = p.data;
      view.stride[i] = static_cast<size_t>(p.stride);
    }
    if (settings.thresholds_given && (settings.min_marker_area_px != applied_.min_marker_area_px ||
                                      settings.max_marker_area_px != applied_.max_marker_area_px ||
                                      settings.min_marker_quality != applied_.min_marker_quality)) {
      if (!markers_.SetThresholds(settings.min_marker_area_px, settings.max_marker_area_px, settings.min_marker_quality,
                                  why)) {
        return false;
      }
      applied_ = settings;
    }
    if (!markers_.Detect(view, &detections_, why)) return false;
    for (const MarkerDetection& d : detections_) {
      v1::MarkerDetection* m = out->add_markers();
      m->set_color_class(classes_[static_cast<size_t>(d.color_class)].name);
      m->set_x(d.x);
      m->set_y(d.y);
      m->set_area_px(d.area_px);
      m->set_quality(d.quality);
      m->set_sigma_px(d.sigma_px);
    }
    if (settings.mode == v1::MODE_CALIBRATION) {
      pattern_detector_.SetEveryNthFrame(settings.pattern_every_nth_frame);
      if (pattern_detector_.Due(frame.frame_index)) {
        const PatternDetection found = pattern_detector_.Detect(view);
        if (found.found) {
          wire::ToWirePattern(pattern_, found, out->mutable_pattern());
        }
      }
    }
    return true;
  }

  const char* name() const override { return "detector"; }

 private:
  std::vector<MarkerColorClass> classes_;
  MarkerDetector markers_;
  EdgePatternDetector pattern_detector_;
  CalibrationPattern pattern_;
  ProcessorSettings applied_;
  std::vector<MarkerDetection> detections_;
};

}  // namespace

std::unique_ptr<FrameProcessor> MakeDetectorProcessor(const EdgeConfig& config, std::string* why) {
  Studio studio;
  try {
    studio = LoadStudio(config.detector.studio);
  } catch (const InputError& e) {
    *why = e.what();
    return nullptr;
  }
  if (!studio.rig || studio.rig->color_classes.empty()) {
    *why = config.detector.studio.string() + ": rig.color_classes: the detector needs the rig's colour classes";
    return nullptr;
  }
  MarkerDetectorOptions options;
  options.matrix = static_cast<YuvMatrix>(config.detector.yuv_matrix);
  std::optional<MarkerDetector> markers = MarkerDetector::Create(studio.rig->color_classes, options, why);
  if (!markers) {
    *why = config.detector.studio.string() + ": " + *why;
    return nullptr;
  }
  return std::make_unique<DetectorProcessor>(studio.rig->color_classes, std::move(*markers), studio.pattern);
}

}  // namespace lightcap::edge
