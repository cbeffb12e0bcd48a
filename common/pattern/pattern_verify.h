// Appearance checks of a pattern detection: the points a detector returned must look like the printed pattern.
//
// OpenCV's detectors (and ours, which start from them) answer "is there a lattice of N feature points?", not "is
// this the printed pattern?": findChessboardCornersSB reads OpenCV's own asymmetric circle photo acircles1.png as
// a full 9x6 chessboard (the circle lattice taken for corners), and a calibration on it reaches a plausible RMS.
// These checks look at the pixels around the returned points, with the pattern's known appearance:
//
//   chessboard: every inner corner is a saddle (a ring around it is dark-light-dark-light: the second angular
//     harmonic carries most of the ring's variation; a square wave of four equal sectors gives 8/π² ≈ 0.81, a
//     blob centre or flat paper ~2/N of noise), and the squares between the corners alternate dark and light:
//     each cell differs from its four neighbours with the sign the chessboard parity predicts.
//   circles: every point is the centre of a disc of the printed diameter: the dark (or light, inverted target)
//     area around it, measured with the refinement's soft threshold, against π(D/2)²·|det J| (J the Jacobian of
//     the board → image homography at that point), and the disc is an ellipse: whitened by its second moments it
//     has no fourth angular harmonic (a square has 0.142 of its mass in it; a merged pair of blobs much more).
//
// The thresholds are fractions of the points (a real board has glare, a fleck of dust, a cut corner) and ratios
// with wide margins around what real photos measure (tests/common/pattern: OpenCV's chessboard and circle photos,
// the ROS fisheye set, rendered grids); their values and why are in pattern_verify.cc. Never throws.
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

#include "common/studio/studio.h"

namespace lightcap {

struct PatternAppearance {
  bool ok = false;
  // When !ok: why, in one line ("the 9x6 'chessboard' has no saddle at 48 of 54 corners and its squares do not
  // alternate (12 % of neighbouring cells): not a chessboard"). Empty when ok.
  std::string why;
  // Chessboard: fraction of corners that are saddles; fraction of neighbouring cell pairs that alternate.
  double saddle_fraction = 0.0;
  double alternation_fraction = 0.0;
  // Circles: median of measured / printed disc area; fraction of circles within the area limits; median
  // symmetric difference with the moment ellipse, as a fraction of the disc's area.
  double median_area_ratio = 0.0;
  double disc_fraction = 0.0;
  double median_ellipse_mismatch = 0.0;
};

// Distance (pixels) from each point of a row-major grid of cv::Size(cols, rows) to its nearest row/column neighbour.
[[nodiscard]] std::vector<double> GridNeighbourDistances(const std::vector<cv::Point2f>& points, cv::Size size);

// `corners` row-major, cv::Size(cols, rows) = pattern.PatternSize(), as cv::findChessboardCorners returns them.
[[nodiscard]] PatternAppearance VerifyChessboardAppearance(const cv::Mat& grey, const CalibrationPattern& pattern,
                                                           const std::vector<cv::Point2f>& corners);

// `centers` row-major in the order of pattern.ObjectPoints(); `dark_circles` false for light circles on a dark
// target (the inverted detector).
[[nodiscard]] PatternAppearance VerifyCircleGridAppearance(const cv::Mat& grey, const CalibrationPattern& pattern,
                                                           const std::vector<cv::Point2f>& centers,
                                                           bool dark_circles);

}  // namespace lightcap
