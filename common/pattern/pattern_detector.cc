// Pattern detection entry point: image conversion, option checks, dispatch by pattern kind.
#include "common/pattern/pattern_detector.h"

#include <opencv2/imgproc.hpp>

namespace lightcap {

const char* PatternDetectionMethodName(PatternDetectionMethod method) {
  switch (method) {
    case PatternDetectionMethod::kNone:
      return "none";
    case PatternDetectionMethod::kOpenCvCircles:
      return "opencv_circles";
    case PatternDetectionMethod::kScaledBlobCircles:
      return "scaled_blob_circles";
    case PatternDetectionMethod::kClusteringCircles:
      return "clustering_circles";
    case PatternDetectionMethod::kInvertedCircles:
      return "inverted_circles";
    case PatternDetectionMethod::kOpenCvChessboard:
      return "opencv_chessboard";
    case PatternDetectionMethod::kSectorChessboard:
      return "sector_chessboard";
  }
  return "unknown";
}

bool PatternDetectorOptions::Check(std::string* why) const {
  if (max_subpix_half_window < 2 || max_subpix_half_window > 64) {
    if (why) *why = "max_subpix_half_window must be in [2, 64] px, got " + std::to_string(max_subpix_half_window);
    return false;
  }
  return true;
}

PatternDetection DetectPattern(const cv::Mat& image, const CalibrationPattern& pattern,
                               const PatternDetectorOptions& options) {
  PatternDetection out;
  std::string why;
  if (!options.Check(&why)) {
    out.message = "invalid detector options: " + why;
    return out;
  }
  if (pattern.rows < 2 || pattern.cols < 2) {
    out.message = "pattern needs at least 2 rows and 2 columns, got " + std::to_string(pattern.rows) + "x" +
                  std::to_string(pattern.cols);
    return out;
  }
  if (image.empty() || image.dims != 2) {
    out.message = "empty image";
    return out;
  }
  cv::Mat grey;
  try {
    cv::Mat eight = image;
    if (image.depth() == CV_16U) {
      image.convertTo(eight, CV_8U, 1.0 / 257.0);
    } else if (image.depth() != CV_8U) {
      out.message = "unsupported image depth (expected 8 or 16 bits per channel)";
      return out;
    }
    if (eight.channels() == 1) {
      grey = eight;
    } else if (eight.channels() == 3) {
      cv::cvtColor(eight, grey, cv::COLOR_BGR2GRAY);
    } else if (eight.channels() == 4) {
      cv::cvtColor(eight, grey, cv::COLOR_BGRA2GRAY);
    } else {
      out.message = "unsupported channel count " + std::to_string(eight.channels());
      return out;
    }
  } catch (const cv::Exception& e) {
    out.message = std::string("image conversion failed: ") + e.what();
    return out;
  }
  switch (pattern.kind) {
    case PatternKind::kAsymmetricCircles:
      return DetectCircleGrid(grey, pattern, options);
    case PatternKind::kChessboard:
      return DetectChessboard(grey, pattern, options);
  }
  out.message = "unknown pattern kind";
  return out;
}

}  // namespace lightcap
