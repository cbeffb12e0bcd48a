// EdgePatternDetector: the shared pattern detector on a frame's Y plane.
#include "edge/detect/edge_pattern_detector.h"

#include <opencv2/imgproc.hpp>

#include <string>

namespace lightcap::edge {

cv::Mat EdgePatternDetector::GreyOf(const FrameView& frame, cv::Mat* scratch) {
  if (!CheckFrameView(frame, nullptr)) return cv::Mat();
  // cv::Mat over foreign memory is read-only by contract here: the detectors do not write their input.
  uint8_t* data = const_cast<uint8_t*>(frame.plane[0]);
  if (frame.format != PixelFormat::kBgr) return cv::Mat(frame.height, frame.width, CV_8UC1, data, frame.stride[0]);
  const cv::Mat bgr(frame.height, frame.width, CV_8UC3, data, frame.stride[0]);
  cv::cvtColor(bgr, *scratch, cv::COLOR_BGR2GRAY);
  return *scratch;
}

PatternDetection EdgePatternDetector::Detect(const FrameView& frame) {
  std::string why;
  if (!CheckFrameView(frame, &why)) {
    PatternDetection d;
    d.message = why;
    return d;
  }
  try {
    return DetectPattern(GreyOf(frame, &grey_scratch_), pattern_, options_);
  } catch (const std::exception& e) {  // DetectPattern does not throw; cvtColor could (allocation)
    PatternDetection d;
    d.message = std::string("pattern detector: ") + e.what();
    return d;
  }
}

}  // namespace lightcap::edge
