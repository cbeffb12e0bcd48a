// Chessboard inner corners: OpenCV's classic detector + cornerSubPix, and findChessboardCornersSB as fallback.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/pattern/pattern_detector.h"
#include "common/pattern/pattern_verify.h"

namespace lightcap {
namespace {

// Smallest distance between grid neighbours (along rows and columns), pixels.
double MinNeighbourDistance(const std::vector<cv::Point2f>& corners, cv::Size size) {
  double d = HUGE_VAL;
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      const cv::Point2f& p = corners[r * size.width + c];
      if (c + 1 < size.width) d = std::min(d, cv::norm(p - corners[r * size.width + c + 1]));
      if (r + 1 < size.height) d = std::min(d, cv::norm(p - corners[(r + 1) * size.width + c]));
    }
  }
  return d;
}

}  // namespace

PatternDetection DetectChessboard(const cv::Mat& grey, const CalibrationPattern& pattern,
                                  const PatternDetectorOptions& options) {
  PatternDetection out;
  const cv::Size size = pattern.PatternSize();
  std::vector<cv::Point2f> corners;
  std::string error, rejected;
  // A detection that fails the appearance check is dropped (the next detector is tried) and its reason kept.
  const auto accept = [&](PatternDetectionMethod method) {
    if (options.verify_appearance) {
      const PatternAppearance a = VerifyChessboardAppearance(grey, pattern, corners);
      if (!a.ok) {
        rejected = a.why;
        return;
      }
    }
    out.method = method;
  };
  try {
    // OpenCV's samples/cpp/calibration.cpp, flags and refinement included, so results compare with its output.
    if (cv::findChessboardCorners(
            grey, size, corners,
            cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK) &&
        static_cast<int>(corners.size()) == size.area()) {
      const double d_min = MinNeighbourDistance(corners, size);
      const int half = options.adapt_subpix_window
                           ? std::clamp(static_cast<int>(0.4 * d_min), 2, options.max_subpix_half_window)
                           : options.max_subpix_half_window;
      cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 1e-4));
      accept(PatternDetectionMethod::kOpenCvChessboard);
    }
    if (out.method == PatternDetectionMethod::kNone && options.use_fallbacks) {
      corners.clear();
      if (cv::findChessboardCornersSB(grey, size, corners,
                                      cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY) &&
          static_cast<int>(corners.size()) == size.area()) {
        accept(PatternDetectionMethod::kSectorChessboard);
      }
    }
  } catch (const cv::Exception& e) {
    error = e.what();
    out.method = PatternDetectionMethod::kNone;
  }
  if (out.method == PatternDetectionMethod::kNone) {
    out.message = "no " + std::to_string(pattern.cols) + "x" + std::to_string(pattern.rows) +
                  " chessboard (inner corners) found (tried opencv_chessboard" +
                  (options.use_fallbacks ? ", sector_chessboard)" : ")");
    if (!rejected.empty()) out.message += "; rejected: " + rejected;
    if (!error.empty()) out.message += "; OpenCV: " + error;
    return out;
  }
  out.found = true;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    out.image_points.emplace_back(corners[i].x, corners[i].y);
    out.point_ids.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace lightcap
