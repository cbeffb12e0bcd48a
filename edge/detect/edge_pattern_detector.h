// The calibration-mode pattern detector of the edge: common/pattern's detector run on the frame's Y plane.
//
// The circle-grid (or chessboard) detector is the host's (common/pattern/pattern_detector.h, OpenCV's
// findCirclesGrid with fallbacks and grey-level centre refinement). A YUV frame's Y plane is its grey image, so the
// edge wraps it in place as a CV_8UC1 cv::Mat with the frame's stride: no BGR conversion, no copy. BGR frames are
// converted to grey first. It costs tens of milliseconds a frame (docs/edge.md "Pattern detector"), so calibration
// mode runs it on every Nth frame only (SetMode.pattern_every_nth_frame), and tracking never waits for it.
//
//   EdgePatternDetector pattern(studio.pattern, {}, 5);
//   if (pattern.Due(frame_index)) { PatternDetection p = pattern.Detect(view); ... }
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>

#include "common/pattern/pattern_detector.h"
#include "common/studio/studio.h"
#include "edge/detect/frame_view.h"

namespace lightcap::edge {

class EdgePatternDetector {
 public:
  // every_nth_frame: run on frames whose index is a multiple of it; 0 means 1 (as SetMode).
  EdgePatternDetector(const CalibrationPattern& pattern, const PatternDetectorOptions& options,
                      uint32_t every_nth_frame = 1)
      : pattern_(pattern), options_(options) {
    SetEveryNthFrame(every_nth_frame);
  }

  void SetEveryNthFrame(uint32_t n) { every_nth_ = n == 0 ? 1 : n; }
  uint32_t every_nth_frame() const { return every_nth_; }
  // Whether the frame with this source index is one the detector runs on.
  bool Due(uint64_t frame_index) const { return frame_index % every_nth_ == 0; }

  // Detects the pattern in `frame` (any format). An invalid view gives found = false with the reason in
  // message. Never throws.
  [[nodiscard]] PatternDetection Detect(const FrameView& frame);

  // The grey image the detector sees: the Y plane in place for NV12 / I420 (no copy; valid while the frame's
  // buffer is), a converted copy for BGR. Empty for an invalid view.
  static cv::Mat GreyOf(const FrameView& frame, cv::Mat* scratch);

 private:
  CalibrationPattern pattern_;
  PatternDetectorOptions options_;
  uint32_t every_nth_ = 1;
  cv::Mat grey_scratch_;
};

}  // namespace lightcap::edge
