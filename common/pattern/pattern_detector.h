// Calibration-pattern detection in one image (asymmetric circle grid, chessboard), shared by host and edge.
//
// The reference paths are OpenCV's detectors, so a detection agrees with what OpenCV users get:
//   asymmetric circles: cv::findCirclesGrid(CALIB_CB_ASYMMETRIC_GRID) with OpenCV's default blob detector;
//   chessboard:         cv::findChessboardCorners(ADAPTIVE_THRESH | NORMALIZE_IMAGE | FAST_CHECK) + cornerSubPix,
//                       as OpenCV's samples/cpp/calibration.cpp.
// Where those fail, fallbacks take over (each reported in PatternDetection::method):
//   circles: a blob detector whose area limits follow the image size (OpenCV's defaults stop at 5000 px², i.e.
//            circles of ≤ 80 px diameter, and start at 25 px²), then the same with CALIB_CB_CLUSTERING (robust to
//            strong perspective), then the image inverted (white circles on black);
//   chessboard: cv::findChessboardCornersSB (EXHAUSTIVE | ACCURACY), robust to blur and strong distortion.
// Every detection is then checked against the pattern's appearance (pattern_verify.h: saddles and alternating
// squares for a chessboard, dark discs of the printed diameter for circles); one that fails is not returned (the
// next fallback is tried) and the message says why, so that a lattice of something else never calibrates.
// Circle centres can then be refined on the grey image (PatternDetectorOptions::refine_circle_centers): an
// intensity-weighted centroid of each circle's darkness, iterated on a window re-centred on the estimate, which uses
// the anti-aliased edge pixels that the binary blob contours of OpenCV throw away.
//
// No exceptions leave this file (the edge runs it in its capture loop): an OpenCV error inside a detector is caught
// and returned as found = false with the message. No Ceres here (edge builds have none).
//
//   CalibrationPattern pattern{PatternKind::kAsymmetricCircles, 11, 4, 0.02, 0.015};
//   PatternDetection d = DetectPattern(grey, pattern);
//   if (d.found) { for (size_t i = 0; i < d.image_points.size(); ++i) use(d.point_ids[i], d.image_points[i]); }
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

#include "common/studio/studio.h"

namespace lightcap {

// How a detection was obtained (PatternDetection::method).
enum class PatternDetectionMethod {
  kNone,               // not found
  kOpenCvCircles,      // cv::findCirclesGrid with OpenCV's default SimpleBlobDetector
  kScaledBlobCircles,  // findCirclesGrid with a blob detector scaled to the image size
  kClusteringCircles,  // the same with CALIB_CB_CLUSTERING
  kInvertedCircles,    // one of the above on the inverted image (light circles on a dark target)
  kOpenCvChessboard,   // cv::findChessboardCorners + cornerSubPix
  kSectorChessboard,   // cv::findChessboardCornersSB
};

// "none", "opencv_circles", "scaled_blob_circles", "clustering_circles", "inverted_circles", "opencv_chessboard",
// "sector_chessboard".
const char* PatternDetectionMethodName(PatternDetectionMethod method);

struct PatternDetectorOptions {
  // Try the fallbacks of the file comment when OpenCV's reference path finds nothing.
  bool use_fallbacks = true;
  // Check each detection against the pattern's appearance (file comment). Off = OpenCV's answer as it is.
  bool verify_appearance = true;
  // Refine circle centres by the grey-level centroid (file comment). Off = OpenCV's blob centres unchanged.
  bool refine_circle_centers = true;
  // Chessboard: cornerSubPix half-window (pixels) is min(this, 0.4 × the smallest distance between neighbouring
  // corners), so that the window (2·half + 1 wide) never reaches the next corner: a window that does pulls the
  // corner towards its neighbours (OpenCV's left02.jpg, 22 px squares, with OpenCV's fixed half-window of 11:
  // calibration RMS 0.41 px instead of 0.18 px). 11 is OpenCV's sample value.
  int max_subpix_half_window = 11;
  // false: always max_subpix_half_window, as OpenCV's samples/cpp/calibration.cpp (to reproduce its results).
  bool adapt_subpix_window = true;
  // True when usable; otherwise false and *why (if not null) says which field is wrong.
  bool Check(std::string* why) const;
};

// One image's detection. When found, image_points[i] is the pixel (OpenCV convention: (0, 0) is the centre of the
// top-left pixel) of pattern point point_ids[i], an index into CalibrationPattern::ObjectPoints() (row-major).
// The detectors here return whole boards (point_ids = 0..N−1); observations built elsewhere (the simulator, edge
// messages) may be partial, which is why the ids are carried.
struct PatternDetection {
  bool found = false;
  PatternDetectionMethod method = PatternDetectionMethod::kNone;
  std::vector<Eigen::Vector2d> image_points;  // pixels
  std::vector<int> point_ids;
  // Circles refined: RMS of the refinement shifts (pixels), and how many centres kept OpenCV's value because
  // their refinement was unreliable (window clipped by the image border, or the centroid moved too far).
  double refinement_rms_shift_px = 0.0;
  int num_refinements_rejected = 0;
  // Why nothing was found (found = false), in one line, e.g. "no 4x11 asymmetric circle grid found (tried
  // opencv_circles, scaled_blob_circles, clustering_circles, inverted_circles)", with the appearance check's
  // reason when a detector found a lattice that is not the pattern ("…; rejected: the 9x6 'chessboard' found is
  // not one: 50 of 54 corners are no saddle …").
  std::string message;
};

// Detects `pattern` in an 8-bit grey or BGR image (16-bit images are scaled to 8 bits). Never throws.
[[nodiscard]] PatternDetection DetectPattern(const cv::Mat& image, const CalibrationPattern& pattern,
                                             const PatternDetectorOptions& options = {});

// The two detectors behind DetectPattern; `grey` must be CV_8UC1.
[[nodiscard]] PatternDetection DetectCircleGrid(const cv::Mat& grey, const CalibrationPattern& pattern,
                                                const PatternDetectorOptions& options);
[[nodiscard]] PatternDetection DetectChessboard(const cv::Mat& grey, const CalibrationPattern& pattern,
                                                const PatternDetectorOptions& options);

// Refines circle centres in place (the refinement of the file comment); `centers` are in the grid's row-major
// order with `pattern_size` = cv::Size(cols, rows), used to find each circle's neighbours. Returns the number of
// centres left unchanged because their refinement was unreliable; *rms_shift_px gets the RMS shift of the others.
int RefineCircleCenters(const cv::Mat& grey, cv::Size pattern_size, std::vector<cv::Point2f>* centers,
                        double* rms_shift_px);

}  // namespace lightcap
