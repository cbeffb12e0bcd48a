// Tests of pattern detection: OpenCV's real test images reproduce OpenCV's centres, chessboards and fisheye boards
// are found, rendered grids with known centres measure the refinement, and bad input gets a message, not a throw.
#include "common/pattern/pattern_detector.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>
#include <string>

#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

CalibrationPattern Circles(int rows, int cols, double spacing_m = 0.02) {
  CalibrationPattern p;
  p.kind = PatternKind::kAsymmetricCircles;
  p.rows = rows;
  p.cols = cols;
  p.spacing_m = spacing_m;
  p.circle_diameter_m = 0.5 * spacing_m;
  return p;
}

CalibrationPattern Chessboard(int rows, int cols, double square_m) {
  CalibrationPattern p;
  p.kind = PatternKind::kChessboard;
  p.rows = rows;
  p.cols = cols;
  p.spacing_m = square_m;
  return p;
}

// OpenCV's acircles1..9 with their expected centres; sizes from SOURCE.txt (OpenCV Size(cols, rows)).
struct AcirclesCase {
  int index;
  int cols;
  int rows;
};
constexpr AcirclesCase kAcircles[] = {{1, 7, 13}, {2, 7, 13}, {3, 7, 13}, {4, 5, 5}, {5, 5, 5},
                                      {6, 5, 5},  {7, 3, 9},  {8, 3, 9},  {9, 3, 9}};

std::vector<cv::Point2f> ReadExpected(const std::filesystem::path& file) {
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  cv::Mat m;
  fs["corners"] >> m;
  std::vector<cv::Point2f> out;
  m = m.reshape(2, static_cast<int>(m.total()));
  for (int i = 0; i < m.rows; ++i) out.push_back(m.at<cv::Point2f>(i));
  return out;
}

// RMS distance of image points from the best homography of the pattern plane (pixels): the part of the points
// that no planar perspective explains (detector noise plus lens distortion).
double HomographyResidualRms(const CalibrationPattern& pattern, const std::vector<cv::Point2f>& image) {
  std::vector<cv::Point2f> plane;
  for (const Eigen::Vector3d& p : pattern.ObjectPoints()) plane.emplace_back(p.x(), p.y());
  const cv::Mat H = cv::findHomography(plane, image, 0);
  std::vector<cv::Point2f> mapped;
  cv::perspectiveTransform(plane, mapped, H);
  double s = 0;
  for (std::size_t i = 0; i < image.size(); ++i) s += std::pow(cv::norm(mapped[i] - image[i]), 2);
  return std::sqrt(s / image.size());
}

// The reference path must return OpenCV's own output: the .dat files were written by OpenCV's detector and
// OpenCV 4.6 reproduces them exactly (SOURCE.txt), so anything above float rounding (~3e-5 px at 640 px) is a bug.
TEST(CircleGridDetector, OpenCvPathReproducesExpectedCentres) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480");
  PatternDetectorOptions options;
  options.refine_circle_centers = false;
  for (const AcirclesCase& c : kAcircles) {
    SCOPED_TRACE("acircles" + std::to_string(c.index));
    const cv::Mat grey =
        cv::imread((dir / ("acircles" + std::to_string(c.index) + ".png")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    const std::vector<cv::Point2f> expected =
        ReadExpected(dir / ("acircles_corners" + std::to_string(c.index) + ".dat"));
    ASSERT_EQ(static_cast<int>(expected.size()), c.rows * c.cols);
    const PatternDetection d = DetectPattern(grey, Circles(c.rows, c.cols), options);
    ASSERT_TRUE(d.found) << d.message;
    EXPECT_EQ(d.method, PatternDetectionMethod::kOpenCvCircles);
    ASSERT_EQ(d.image_points.size(), expected.size());
    double max_err = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(d.point_ids[i], static_cast<int>(i));
      max_err =
          std::max(max_err, std::hypot(d.image_points[i].x() - expected[i].x, d.image_points[i].y() - expected[i].y));
    }
    EXPECT_LE(max_err, 1e-4);
  }
}

// With refinement (the default) the centres move by the difference between OpenCV's binary-contour centroids and
// the grey-level centroid. Both estimate the same point; OpenCV's own detector regression bar for these images is
// 1 px maximum (opencv/modules/calib3d/test/test_chesscorners.cpp, "precise" check), and the refinement must stay
// well inside it: a shift above 0.5 px would mean a different point, not a better estimate of the same one.
TEST(CircleGridDetector, RefinedCentresStayOnOpenCvCentres) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480");
  for (const AcirclesCase& c : kAcircles) {
    SCOPED_TRACE("acircles" + std::to_string(c.index));
    const cv::Mat grey =
        cv::imread((dir / ("acircles" + std::to_string(c.index) + ".png")).string(), cv::IMREAD_GRAYSCALE);
    const std::vector<cv::Point2f> expected =
        ReadExpected(dir / ("acircles_corners" + std::to_string(c.index) + ".dat"));
    const PatternDetection d = DetectPattern(grey, Circles(c.rows, c.cols));
    ASSERT_TRUE(d.found) << d.message;
    ASSERT_EQ(d.image_points.size(), expected.size());
    double max_err = 0, sum_sq = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const double e = std::hypot(d.image_points[i].x() - expected[i].x, d.image_points[i].y() - expected[i].y);
      max_err = std::max(max_err, e);
      sum_sq += e * e;
    }
    std::vector<cv::Point2f> refined;
    for (const Eigen::Vector2d& p : d.image_points) refined.emplace_back(p.x(), p.y());
    std::printf(
        "acircles%d: refinement shift rms %.3f max %.3f px, %d kept; homography residual rms opencv %.4f "
        "refined %.4f px\n",
        c.index, std::sqrt(sum_sq / expected.size()), max_err, d.num_refinements_rejected,
        HomographyResidualRms(Circles(c.rows, c.cols), expected),
        HomographyResidualRms(Circles(c.rows, c.cols), refined));
    EXPECT_LE(max_err, 0.5);
  }
}

// A rendered view of an asymmetric grid: 6x6 supersampled coverage (anti-aliased edges), Gaussian blur of
// blur_px, a shading gradient across the target and Gaussian sensor noise, with the exact image of every circle's
// centre: the centre of the ellipse that the circle projects to (conic H⁻ᵀ·C·H⁻¹), which is what a centroid
// estimates (it differs from the projected circle centre by the perspective bias, a property of the target).
struct RenderedGrid {
  cv::Mat grey;
  std::vector<Eigen::Vector2d> ellipse_centres;
};

RenderedGrid RenderGrid(const CalibrationPattern& pattern, const cv::Matx33d& H, double blur_px, double noise_grey,
                        std::mt19937_64& rng, double shading_grey = 40.0) {
  const cv::Size size(640, 480);
  const std::vector<Eigen::Vector3d> centres = pattern.ObjectPoints();
  const double radius = 0.5 * pattern.circle_diameter_m;
  const cv::Matx33d Hinv = H.inv();
  cv::Mat coverage(size, CV_64F, cv::Scalar(0));
  constexpr int kSub = 6;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      int inside = 0;
      for (int sy = 0; sy < kSub; ++sy) {
        for (int sx = 0; sx < kSub; ++sx) {
          const cv::Vec3d q = Hinv * cv::Vec3d(x - 0.5 + (sx + 0.5) / kSub, y - 0.5 + (sy + 0.5) / kSub, 1.0);
          const double px = q[0] / q[2], py = q[1] / q[2];
          // Nearest circle: row from y, column from x and the row's half-spacing offset.
          const int i = static_cast<int>(std::lround(py / pattern.spacing_m));
          if (i < 0 || i >= pattern.rows) continue;
          const int j = static_cast<int>(std::lround((px / pattern.spacing_m - (i % 2)) / 2.0));
          if (j < 0 || j >= pattern.cols) continue;
          const Eigen::Vector3d& c = centres[i * pattern.cols + j];
          if (std::hypot(px - c.x(), py - c.y()) <= radius) ++inside;
        }
      }
      coverage.at<double>(y, x) = inside / double(kSub * kSub);
    }
  }
  if (blur_px > 0) cv::GaussianBlur(coverage, coverage, cv::Size(0, 0), blur_px);
  RenderedGrid out;
  out.grey.create(size, CV_8U);
  std::normal_distribution<double> noise(0.0, noise_grey);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const double background = 200.0 - shading_grey * x / size.width;  // shading across the target
      const double v = background - (background - 30.0) * coverage.at<double>(y, x) + noise(rng);
      out.grey.at<uchar>(y, x) = cv::saturate_cast<uchar>(v);
    }
  }
  for (const Eigen::Vector3d& c : centres) {
    const cv::Matx33d C(1, 0, -c.x(), 0, 1, -c.y(), -c.x(), -c.y(), c.x() * c.x() + c.y() * c.y() - radius * radius);
    const cv::Matx33d E = Hinv.t() * C * Hinv;
    const cv::Matx22d A(E(0, 0), E(0, 1), E(1, 0), E(1, 1));
    const cv::Vec2d centre = -(A.inv() * cv::Vec2d(E(0, 2), E(1, 2)));
    out.ellipse_centres.emplace_back(centre[0], centre[1]);
  }
  return out;
}

// Pattern plane (metres) → pixels for a pinhole camera (f = 700 px) looking at the grid from 0.45 m, tilted.
cv::Matx33d ViewHomography(double tilt_x_deg, double tilt_y_deg, const CalibrationPattern& pattern) {
  const double ax = tilt_x_deg * M_PI / 180, ay = tilt_y_deg * M_PI / 180;
  const cv::Matx33d Rx(1, 0, 0, 0, std::cos(ax), -std::sin(ax), 0, std::sin(ax), std::cos(ax));
  const cv::Matx33d Ry(std::cos(ay), 0, std::sin(ay), 0, 1, 0, -std::sin(ay), 0, std::cos(ay));
  const cv::Matx33d R = Ry * Rx;
  // Grid centre on the optical axis at 0.45 m.
  const cv::Vec3d centre((2 * pattern.cols - 1) * pattern.spacing_m / 2, (pattern.rows - 1) * pattern.spacing_m / 2, 0);
  const cv::Vec3d t = cv::Vec3d(0, 0, 0.45) - R * centre;
  const cv::Matx33d K(700, 0, 319.5, 0, 700, 239.5, 0, 0, 1);
  const cv::Matx33d Rt(R(0, 0), R(0, 1), t[0], R(1, 0), R(1, 1), t[1], R(2, 0), R(2, 1), t[2]);
  return K * Rt;
}

// Rendered grids with known ellipse centres: the refined centres must beat OpenCV's blob centres and stay within
// the noise-derived bound. Noise propagation for the refinement: circle radius r ≈ 11 px, ~2·2πr ≈ 140 pixels on
// the weight ramp, each with weight noise σ/(0.75·contrast) = 2/(0.75·150) ≈ 0.018; the centroid then moves by
// 0.018·r·√(140/2)/(πr²) ≈ 0.0044 px per axis, 0.006 px in 2-D. 0.03 px is 5× that: above it the estimator is
// biased (window, shading or polarity trouble), not noisy.
TEST(CircleGridDetector, RenderedGridCentresWithinNoise) {
  std::mt19937_64 rng = testing::TestRng();
  CalibrationPattern pattern = Circles(11, 4, 0.02);
  pattern.circle_diameter_m = 0.014;
  for (const auto& [tilt_x, tilt_y] : {std::pair{0.0, 0.0}, {25.0, 0.0}, {20.0, 35.0}, {-30.0, 40.0}}) {
    SCOPED_TRACE("tilt " + std::to_string(tilt_x) + ", " + std::to_string(tilt_y));
    const RenderedGrid view = RenderGrid(pattern, ViewHomography(tilt_x, tilt_y, pattern), 0.8, 2.0, rng);
    double rms[2] = {0, 0};
    for (int refine = 0; refine < 2; ++refine) {
      PatternDetectorOptions options;
      options.refine_circle_centers = refine == 1;
      const PatternDetection d = DetectPattern(view.grey, pattern, options);
      ASSERT_TRUE(d.found) << d.message;
      ASSERT_EQ(d.image_points.size(), view.ellipse_centres.size());
      for (std::size_t i = 0; i < d.image_points.size(); ++i) {
        rms[refine] += (d.image_points[i] - view.ellipse_centres[i]).squaredNorm();
      }
      rms[refine] = std::sqrt(rms[refine] / d.image_points.size());
    }
    std::printf("tilt (%g, %g) deg: centre error rms opencv %.4f px, refined %.4f px\n", tilt_x, tilt_y, rms[0],
                rms[1]);
    EXPECT_LT(rms[1], rms[0]);
    EXPECT_LE(rms[1], 0.03);
  }
}

// The board turned in the image plane all the way round: the ordering must stay the one of the board seen from its
// printed face at every turn (the grid with an odd number of rows is its own mirror image under row i → 10 − i, so
// a detector that chose its order from the image layout could return the board as seen from behind, point 0
// where point 40 is, and calibration would see a camera rotated by up to 180°). Every point is the image of its
// own circle (0.1 px: far above the 0.03 px noise bound of RenderedGridCentresWithinNoise, far below the ≥ 20 px
// between circles of a wrong order).
TEST(CircleGridDetector, OrderFollowsThePrintedFaceAtEveryInPlaneTurn) {
  std::mt19937_64 rng = testing::TestRng();
  CalibrationPattern pattern = Circles(11, 4, 0.02);
  pattern.circle_diameter_m = 0.014;
  for (int roll_deg = 0; roll_deg < 360; roll_deg += 30) {
    SCOPED_TRACE("roll " + std::to_string(roll_deg) + " deg");
    const double a = roll_deg * M_PI / 180;
    const cv::Matx33d T(1, 0, 319.5, 0, 1, 239.5, 0, 0, 1), Ti(1, 0, -319.5, 0, 1, -239.5, 0, 0, 1);
    const cv::Matx33d R(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1);
    const RenderedGrid view = RenderGrid(pattern, T * R * Ti * ViewHomography(15, -10, pattern), 0.8, 2.0, rng);
    const PatternDetection d = DetectPattern(view.grey, pattern);
    ASSERT_TRUE(d.found) << d.message;
    double max_err = 0;
    for (std::size_t i = 0; i < d.image_points.size(); ++i) {
      max_err = std::max(max_err, (d.image_points[i] - view.ellipse_centres[d.point_ids[i]]).norm());
    }
    EXPECT_LT(max_err, 0.1);
  }
}

// Circles of ~82 px diameter (area > 5000 px², OpenCV's default blob limit) are lost by the reference path and found
// by the blob detector scaled to the image.
TEST(CircleGridDetector, LargeCirclesFoundByScaledDetector) {
  std::mt19937_64 rng = testing::TestRng();
  CalibrationPattern pattern = Circles(5, 3, 0.05);
  pattern.circle_diameter_m = 0.053;
  // No shading here: across an 82 px circle it changes the contrast by 3 %, which moves the mid-level crossing of
  // a blurred edge by ~0.03·0.8 px on one side, a bias shared by every centroid detector (measured 0.025 px).
  const RenderedGrid view = RenderGrid(pattern, ViewHomography(5, 0, pattern), 0.8, 2.0, rng, 0.0);
  PatternDetectorOptions options;
  options.use_fallbacks = false;
  EXPECT_FALSE(DetectPattern(view.grey, pattern, options).found);
  const PatternDetection d = DetectPattern(view.grey, pattern);
  ASSERT_TRUE(d.found) << d.message;
  EXPECT_EQ(d.method, PatternDetectionMethod::kScaledBlobCircles);
  double max_err = 0;
  for (std::size_t i = 0; i < d.image_points.size(); ++i) {
    max_err = std::max(max_err, (d.image_points[i] - view.ellipse_centres[i]).norm());
  }
  // Larger circles have more edge pixels: the noise bound of RenderedGridCentresWithinNoise holds a fortiori.
  EXPECT_LE(max_err, 0.03);
}

const char* const kLeftImages[] = {"left01", "left02", "left03", "left04", "left05", "left06", "left07",
                                   "left08", "left09", "left11", "left12", "left13", "left14"};

TEST(ChessboardDetector, FindsEveryOpenCvLeftImage) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_chessboard_640x480");
  for (const char* name : kLeftImages) {
    SCOPED_TRACE(name);
    const cv::Mat grey = cv::imread((dir / (std::string(name) + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    const PatternDetection d = DetectPattern(grey, Chessboard(6, 9, 0.025));
    ASSERT_TRUE(d.found) << d.message;
    EXPECT_EQ(d.method, PatternDetectionMethod::kOpenCvChessboard);
    EXPECT_EQ(d.image_points.size(), 54u);
  }
}

TEST(ChessboardDetector, FindsFisheyeBoards) {
  LIGHTCAP_REQUIRE_DATA(dir, "ros_fisheye_mono_800x503");
  int found = 0;
  for (int i = 0; i < 24; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "left-%04d.png", i);
    const cv::Mat grey = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << name;
    const PatternDetection d = DetectPattern(grey, Chessboard(6, 8, 0.108));
    if (d.found) ++found;
    std::printf("%s: %s %s\n", name, PatternDetectionMethodName(d.method), d.message.c_str());
  }
  // The ROS reference calibration used all 24 views; a detector that loses some would calibrate on less.
  EXPECT_EQ(found, 24);
}

TEST(PatternDetector, BadInputGivesMessageNotThrow) {
  const CalibrationPattern pattern = Circles(11, 4);
  PatternDetection d = DetectPattern(cv::Mat(), pattern);
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.message, "empty image");
  d = DetectPattern(cv::Mat(480, 640, CV_8U, cv::Scalar(128)), pattern);
  EXPECT_FALSE(d.found);
  EXPECT_NE(d.message.find("no 11x4 asymmetric circle grid found"), std::string::npos) << d.message;
  d = DetectPattern(cv::Mat(480, 640, CV_8U, cv::Scalar(128)), Chessboard(6, 9, 0.025));
  EXPECT_NE(d.message.find("no 6x9 chessboard"), std::string::npos) << d.message;
  d = DetectPattern(cv::Mat(480, 640, CV_32F, cv::Scalar(0.5)), pattern);
  EXPECT_NE(d.message.find("unsupported image depth"), std::string::npos) << d.message;
  PatternDetectorOptions options;
  options.max_subpix_half_window = 0;
  d = DetectPattern(cv::Mat(480, 640, CV_8U, cv::Scalar(128)), pattern, options);
  EXPECT_NE(d.message.find("max_subpix_half_window"), std::string::npos) << d.message;
  EXPECT_FALSE(DetectPattern(cv::Mat(480, 640, CV_8U, cv::Scalar(128)), Circles(1, 4)).found);
}

// A BGR image gives the same detection as its grey version (the conversion is OpenCV's BGR2GRAY).
TEST(PatternDetector, ColourImageIsConverted) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480/acircles4.png");
  const cv::Mat grey = cv::imread(dir.string(), cv::IMREAD_GRAYSCALE);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  const PatternDetection a = DetectPattern(grey, Circles(5, 5));
  const PatternDetection b = DetectPattern(bgr, Circles(5, 5));
  ASSERT_TRUE(a.found && b.found);
  for (std::size_t i = 0; i < a.image_points.size(); ++i) EXPECT_EQ(a.image_points[i], b.image_points[i]);
}

}  // namespace
}  // namespace lightcap
