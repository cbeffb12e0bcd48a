// Tests of the appearance checks (common/pattern/pattern_verify.h): on real photos a detector never returns a
// pattern of the other kind (OpenCV's findChessboardCornersSB reads acircles1.png as a 6x9 chessboard without the
// check), nor one on a textured studio image, and every real board of the right kind still passes.
#include "common/pattern/pattern_verify.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "common/pattern/pattern_detector.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

CalibrationPattern Circles(int rows, int cols) {
  CalibrationPattern p;
  p.kind = PatternKind::kAsymmetricCircles;
  p.rows = rows;
  p.cols = cols;
  p.spacing_m = 0.02;
  p.circle_diameter_m = 0.01;
  return p;
}

CalibrationPattern Chessboard(int rows, int cols) {
  CalibrationPattern p;
  p.kind = PatternKind::kChessboard;
  p.rows = rows;
  p.cols = cols;
  p.spacing_m = 0.025;
  return p;
}

std::vector<cv::Point2f> Points(const PatternDetection& d) {
  std::vector<cv::Point2f> out;
  for (const Eigen::Vector2d& p : d.image_points) out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return out;
}

std::vector<std::string> ChessboardPhotos() {
  std::vector<std::string> out;
  for (const char* side : {"left", "right"}) {
    for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14}) {
      char name[32];
      std::snprintf(name, sizeof(name), "%s%02d.jpg", side, i);
      out.push_back(name);
    }
  }
  return out;
}

// Sizes a user might give: the common board sizes and the photos' own lattices read as the other kind (the
// chessboard's 7 rows of 5 dark squares are an asymmetric lattice; the circle photos' 7x13, 5x5 and 3x9 grids
// as corner lattices). Kept short: findChessboardCornersSB takes ~1 s on an image without a board.
const cv::Size kChessboardSizes[] = {{9, 6}, {7, 13}, {5, 5}, {3, 9}};
const cv::Size kCircleSizes[] = {{4, 11}, {5, 7}, {4, 5}, {4, 7}};

// Every real chessboard the detector finds passes the check, with room: the thresholds are not at the edge of
// what real boards measure (0.8 of the corners and cell pairs must pass; real boards pass them all).
TEST(PatternVerify, RealChessboardsPass) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_chessboard_640x480");
  for (const std::string& name : ChessboardPhotos()) {
    SCOPED_TRACE(name);
    const cv::Mat grey = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    PatternDetectorOptions raw;
    raw.verify_appearance = false;
    const PatternDetection d = DetectPattern(grey, Chessboard(6, 9), raw);
    ASSERT_TRUE(d.found) << d.message;
    const PatternAppearance a = VerifyChessboardAppearance(grey, Chessboard(6, 9), Points(d));
    std::printf("%s: saddles %.3f alternation %.3f\n", name.c_str(), a.saddle_fraction, a.alternation_fraction);
    EXPECT_TRUE(a.ok) << a.why;
    EXPECT_EQ(a.saddle_fraction, 1.0);
    EXPECT_EQ(a.alternation_fraction, 1.0);
    EXPECT_TRUE(DetectPattern(grey, Chessboard(6, 9)).found);
  }
}

TEST(PatternVerify, RealFisheyeChessboardsPass) {
  LIGHTCAP_REQUIRE_DATA(dir, "ros_fisheye_mono_800x503");
  for (int i = 0; i < 24; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "left-%04d.png", i);
    SCOPED_TRACE(name);
    const cv::Mat grey = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    PatternDetectorOptions raw;
    raw.verify_appearance = false;
    const PatternDetection d = DetectPattern(grey, Chessboard(6, 8), raw);
    ASSERT_TRUE(d.found) << d.message;
    const PatternAppearance a = VerifyChessboardAppearance(grey, Chessboard(6, 8), Points(d));
    std::printf("%s: saddles %.3f alternation %.3f\n", name, a.saddle_fraction, a.alternation_fraction);
    EXPECT_TRUE(a.ok) << a.why;
    EXPECT_GE(a.saddle_fraction, 0.95);
    EXPECT_GE(a.alternation_fraction, 0.95);
  }
}

// OpenCV's real circle photos, with their own sizes (SOURCE.txt): every grid passes the disc check.
TEST(PatternVerify, RealCircleGridsPass) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480");
  const struct {
    int index, cols, rows;
  } cases[] = {{1, 7, 13}, {2, 7, 13}, {3, 7, 13}, {4, 5, 5}, {5, 5, 5}, {6, 5, 5}, {7, 3, 9}, {8, 3, 9}, {9, 3, 9}};
  for (const auto& c : cases) {
    const std::string name = "acircles" + std::to_string(c.index) + ".png";
    SCOPED_TRACE(name);
    const cv::Mat grey = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty());
    PatternDetectorOptions raw;
    raw.verify_appearance = false;
    raw.refine_circle_centers = false;
    const CalibrationPattern pattern = Circles(c.rows, c.cols);
    const PatternDetection d = DetectPattern(grey, pattern, raw);
    ASSERT_TRUE(d.found) << d.message;
    const PatternAppearance a = VerifyCircleGridAppearance(grey, pattern, Points(d), true);
    std::printf("%s: discs %.3f area ratio %.3f fourth harmonic %.3f\n", name.c_str(), a.disc_fraction,
                a.median_area_ratio, a.median_ellipse_mismatch);
    EXPECT_TRUE(a.ok) << a.why;
    EXPECT_GE(a.disc_fraction, 0.95);
    EXPECT_TRUE(DetectPattern(grey, pattern).found);
  }
}

// The case: without the check, findChessboardCornersSB returns a full 6x9 "chessboard" on acircles1.png;
// the check rejects it and DetectPattern says why, naming the corners that are no saddles.
TEST(PatternVerify, CircleLatticeIsNoChessboard) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480/acircles1.png");
  const cv::Mat grey = cv::imread(dir.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(grey.empty());
  PatternDetectorOptions raw;
  raw.verify_appearance = false;
  const PatternDetection unchecked = DetectPattern(grey, Chessboard(6, 9), raw);
  ASSERT_TRUE(unchecked.found) << "OpenCV no longer finds the false chessboard: " << unchecked.message;
  const PatternAppearance a = VerifyChessboardAppearance(grey, Chessboard(6, 9), Points(unchecked));
  std::printf("acircles1 as a 6x9 chessboard (%s): saddles %.3f alternation %.3f\n",
              PatternDetectionMethodName(unchecked.method), a.saddle_fraction, a.alternation_fraction);
  EXPECT_FALSE(a.ok);
  const PatternDetection d = DetectPattern(grey, Chessboard(6, 9));
  EXPECT_FALSE(d.found);
  EXPECT_NE(d.message.find("rejected: the 6x9 'chessboard' found is not one"), std::string::npos) << d.message;
}

// No chessboard of any plausible size in any real circle photo.
TEST(PatternVerify, NoChessboardInCirclePhotos) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480");
  int rejected = 0;
  for (int i = 1; i <= 9; ++i) {
    const std::string name = "acircles" + std::to_string(i) + ".png";
    const cv::Mat grey = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << name;
    for (const cv::Size& s : kChessboardSizes) {
      const PatternDetection d = DetectPattern(grey, Chessboard(s.height, s.width));
      EXPECT_FALSE(d.found) << name << " " << s.width << "x" << s.height;
      if (d.message.find("rejected") != std::string::npos) ++rejected;
    }
  }
  std::printf("circle photos: %d chessboard detections rejected by the appearance check\n", rejected);
  EXPECT_GE(rejected, 1);  // the acircles1 case above at least: the check, not luck, keeps this test green
}

// No circle grid of any plausible size in any real chessboard photo (dark squares form an asymmetric lattice).
TEST(PatternVerify, NoCircleGridInChessboardPhotos) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_chessboard_640x480");
  int rejected = 0;
  for (const std::string& name : ChessboardPhotos()) {
    const cv::Mat grey = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << name;
    for (const cv::Size& s : kCircleSizes) {
      const PatternDetection d = DetectPattern(grey, Circles(s.height, s.width));
      EXPECT_FALSE(d.found) << name << " " << s.width << "x" << s.height;
      if (d.message.find("rejected") != std::string::npos) ++rejected;
    }
  }
  std::printf("chessboard photos: %d circle-grid detections rejected by the appearance check\n", rejected);
  EXPECT_GE(rejected, 1);  // OpenCV's findCirclesGrid does take the squares for circles in some of them
}

// Textured real scenes (the Poly Haven studio panoramas, tone-mapped to 8 bits): nothing is found.
TEST(PatternVerify, NothingInTexturedStudioImages) {
  LIGHTCAP_REQUIRE_DATA(dir, "polyhaven_studio_hdr");
  for (const char* name : {"brown_photostudio_06_1k.hdr", "studio_small_08_1k.hdr"}) {
    const cv::Mat hdr = cv::imread((dir / name).string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
    ASSERT_FALSE(hdr.empty()) << name;
    cv::Mat grey32, grey;
    cv::cvtColor(hdr, grey32, cv::COLOR_BGR2GRAY);
    cv::Mat tone = grey32 / (grey32 + 1.0f);  // Reinhard: the dark studio's texture stays visible
    cv::pow(tone, 1.0 / 2.2, tone);
    tone.convertTo(grey, CV_8U, 255.0);
    for (const cv::Size& s : {cv::Size(9, 6), cv::Size(7, 5)}) {
      EXPECT_FALSE(DetectPattern(grey, Chessboard(s.height, s.width)).found) << name << " " << s;
    }
    for (const cv::Size& s : kCircleSizes) {
      EXPECT_FALSE(DetectPattern(grey, Circles(s.height, s.width)).found) << name << " " << s;
    }
  }
}

// A wrong circle_diameter_m is named: the real grid is found with the right diameter and refused, with the
// measured area ratio in the message, when studio.yaml's diameter is 3x too large.
TEST(PatternVerify, WrongPrintedDiameterIsNamed) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480/acircles4.png");
  const cv::Mat grey = cv::imread(dir.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(grey.empty());
  CalibrationPattern pattern = Circles(5, 5);
  ASSERT_TRUE(DetectPattern(grey, pattern).found);
  pattern.circle_diameter_m = 0.028;  // the largest a 0.02 m grid allows is 0.0283
  const PatternDetection d = DetectPattern(grey, pattern);
  EXPECT_FALSE(d.found) << PatternDetectionMethodName(d.method);
  EXPECT_NE(d.message.find("discs of the printed diameter"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("circle_diameter_m 0.028"), std::string::npos) << d.message;
}

}  // namespace
}  // namespace lightcap
