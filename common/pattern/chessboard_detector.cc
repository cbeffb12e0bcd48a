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
      const std::vector<double> nn = GridNeighbourDistances(corners, size);
      const double d_min = *std::min_element(nn.begin(), nn.end());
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
    out.message = "no " + PatternSizeText(pattern.rows, pattern.cols) +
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
