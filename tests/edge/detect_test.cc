// Tests of edge/detect on frames drawn in code (no simulator): they run under qemu in the aarch64 build.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "edge/detect/edge_pattern_detector.h"
#include "edge/detect/marker_detector.h"
#include "tests/edge/detect_synthetic.h"
#include "tests/testing/test_support.h"

namespace lightcap::edge {
namespace {

using testing::DefaultColorClasses;
using testing::SyntheticDisc;

std::vector<uint8_t> ToNv12(const std::vector<uint8_t>& bgr, int w, int h) {
  FrameView view;
  std::string why;
  EXPECT_TRUE(MakeFrameView(PixelFormat::kBgr, bgr.data(), bgr.size(), w, h, 0, &view, &why)) << why;
  std::vector<uint8_t> nv12(static_cast<std::size_t>(w) * h * 3 / 2);
  ConvertBgrToNv12(view, YuvMatrix::kBt601Limited, nv12.data());
  return nv12;
}

std::vector<MarkerDetection> Detect(MarkerDetector& detector, const std::vector<uint8_t>& nv12, int w, int h) {
  FrameView view;
  std::string why;
  std::vector<MarkerDetection> out;
  EXPECT_TRUE(MakeFrameView(PixelFormat::kNv12, nv12.data(), nv12.size(), w, h, 0, &view, &why)) << why;
  EXPECT_TRUE(detector.Detect(view, &out, &why)) << why;
  return out;
}

// The table classifies every chroma pair and luma sum exactly as MarkerColorClass::Contains does on the HSV of
// the R'G'B' they decode to (unclamped), away from the class boundaries by more than rounding (1e-9).
TEST(ChromaClassTable, AgreesWithTheHsvDefinitionOfTheClasses) {
  const std::vector<MarkerColorClass> classes = DefaultColorClasses();
  for (const YuvMatrix m : {YuvMatrix::kBt601Limited, YuvMatrix::kBt709Limited, YuvMatrix::kBt601Full}) {
    std::string why;
    const std::optional<ChromaClassTable> table = ChromaClassTable::Build(classes, m, &why);
    ASSERT_TRUE(table) << why;
    const YuvCoefficients c = CoefficientsOf(m);
    std::mt19937_64 rng = lightcap::testing::TestRng();
    std::uniform_int_distribution<int> byte(0, 255), sum(0, 1020);
    int disagree = 0, in_class = 0;
    for (int k = 0; k < 200000; ++k) {
      const int cb = byte(rng), cr = byte(rng), s = sum(rng);
      const double yp = (0.25 * s - c.y_offset) / c.y_scale, u = (cb - 128.0) / c.c_scale, v = (cr - 128.0) / c.c_scale;
      const double r = yp + 2 * (1 - c.kr) * v, b = yp + 2 * (1 - c.kb) * u;
      const double g = (yp - c.kr * r - c.kb * b) / (1 - c.kr - c.kb);
      const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), chroma = mx - mn;
      int expected = 0;
      bool near_boundary = false;
      if (chroma > 1e-12 && mx > 0) {
        double h = mx == r ? 60 * (g - b) / chroma : mx == g ? 120 + 60 * (b - r) / chroma : 240 + 60 * (r - g) / chroma;
        if (h < 0) h += 360;
        for (std::size_t q = 0; q < classes.size(); ++q) {
          const double sat = chroma / mx;
          near_boundary |= std::abs(sat - classes[q].min_saturation) < 1e-9 || std::abs(mx - classes[q].min_value) < 1e-9;
          if (classes[q].Contains(h * std::numbers::pi / 180, sat, mx)) expected = static_cast<int>(q) + 1;
        }
      }
      if (near_boundary) continue;
      in_class += expected != 0;
      disagree += table->Classify(static_cast<uint8_t>(cb), static_cast<uint8_t>(cr), s) != expected;
    }
    EXPECT_EQ(disagree, 0) << YuvMatrixName(m);
    EXPECT_GT(in_class, 1000) << YuvMatrixName(m);  // the draw reaches the classes
  }
}

// Discs of every class, radius 4–14 px, random sub-pixel centres: all found with their class, centroids within
// 0.05 px RMS of the exact centres (issue 7's bar; colours mix linearly here, the model error is ~0.01 px) and
// areas within 3 % (block coverage estimates), quality near 1; nothing else found.
TEST(MarkerDetector, FindsSyntheticDiscsWithSubPixelCentroids) {
  std::mt19937_64 rng = lightcap::testing::TestRng();
  std::uniform_real_distribution<double> frac(0.0, 1.0), radius(4.0, 14.0);
  const int w = 640, h = 480;
  std::optional<MarkerDetector> detector = MarkerDetector::Create(DefaultColorClasses(), {}, nullptr);
  ASSERT_TRUE(detector);
  double sum2 = 0;
  int n = 0;
  for (int frame = 0; frame < 6; ++frame) {
    std::vector<SyntheticDisc> discs;
    for (int k = 0; k < 12; ++k) {
      SyntheticDisc d;
      d.x = 40 + 140 * (k % 4) + frac(rng);
      d.y = 60 + 140 * (k / 4) + frac(rng);
      d.radius_px = radius(rng);
      testing::ClassColour(k % 4, d.rgb);
      discs.push_back(d);
    }
    const std::vector<MarkerDetection> found = Detect(*detector, ToNv12(testing::DrawDiscs(w, h, discs, frame), w, h), w, h);
    EXPECT_EQ(found.size(), discs.size());
    for (std::size_t k = 0; k < discs.size(); ++k) {
      const MarkerDetection* best = nullptr;
      for (const MarkerDetection& m : found) {
        if (std::hypot(m.x - discs[k].x, m.y - discs[k].y) < 2.0) best = &m;
      }
      ASSERT_NE(best, nullptr) << "disc " << k << " of frame " << frame;
      EXPECT_EQ(best->color_class, static_cast<int>(k % 4));
      const double area = std::numbers::pi * discs[k].radius_px * discs[k].radius_px;
      EXPECT_NEAR(best->area_px / area, 1.0, 0.03) << "radius " << discs[k].radius_px;
      EXPECT_GT(best->quality, 0.85);
      sum2 += std::pow(best->x - discs[k].x, 2) + std::pow(best->y - discs[k].y, 2), ++n;
    }
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("%d discs: centroid RMS %.4f px\n", n, rms);
  EXPECT_LE(rms, 0.05);
}

// Size and shape rejections: too small, too large, elongated (quality), touching the border; each counted.
TEST(MarkerDetector, RejectsWrongSizesShapesAndBorderBlobs) {
  const int w = 640, h = 480;
  std::vector<SyntheticDisc> discs(4);
  for (SyntheticDisc& d : discs) testing::ClassColour(0, d.rgb);
  discs[0].x = 100.3, discs[0].y = 100.6, discs[0].radius_px = 8;                         // kept
  discs[1].x = 300.5, discs[1].y = 100.2, discs[1].radius_px = 40;                        // too large
  discs[2].x = 100.5, discs[2].y = 300.5, discs[2].radius_px = 20, discs[2].axis_ratio = 0.2;  // elongated
  discs[3].x = 0.0, discs[3].y = 400.0, discs[3].radius_px = 10;                          // cut by the border
  MarkerDetectorOptions options;
  options.max_area_px = 2000;  // the 40 px disc has 5027 px²
  options.min_quality = 0.5;   // the 0.2-ratio ellipse has quality ≈ 0.2
  std::optional<MarkerDetector> detector = MarkerDetector::Create(DefaultColorClasses(), options, nullptr);
  ASSERT_TRUE(detector);
  const std::vector<MarkerDetection> found = Detect(*detector, ToNv12(testing::DrawDiscs(w, h, discs, 1), w, h), w, h);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].x, 100.3, 0.05);
  const MarkerRejects& r = detector->last_stats().rejects;
  EXPECT_EQ(r.too_large, 1);
  EXPECT_EQ(r.low_quality, 1);
  EXPECT_EQ(r.at_border, 1);
  // Raising the minimum area past the kept disc (201 px²) rejects it as too small, and the ellipse (251 px²) too,
  // now before its shape is looked at.
  std::string why;
  ASSERT_TRUE(detector->SetThresholds(300, 2000, 0.5, &why)) << why;
  EXPECT_TRUE(Detect(*detector, ToNv12(testing::DrawDiscs(w, h, discs, 1), w, h), w, h).empty());
  EXPECT_EQ(detector->last_stats().rejects.too_small, 2);
  EXPECT_EQ(detector->last_stats().rejects.low_quality, 0);
}

// Grey-only frames (textured background, a circle-grid board) give no marker.
TEST(MarkerDetector, GreyFramesGiveNoMarker) {
  const int w = 1280, h = 720;
  std::optional<MarkerDetector> detector = MarkerDetector::Create(DefaultColorClasses(), {}, nullptr);
  ASSERT_TRUE(detector);
  const std::vector<uint8_t> grid = testing::DrawCircleGrid(w, h, 11, 4, 30, 20, 400, 150, 2);
  EXPECT_TRUE(Detect(*detector, ToNv12(grid, w, h), w, h).empty());
  EXPECT_EQ(detector->last_stats().runs, 0);
}

// Bad frames and settings: a clear one-line error naming what is wrong, never a crash or a read past the buffer.
TEST(MarkerDetector, BadInputGivesAClearError) {
  std::vector<uint8_t> buffer(640 * 480 * 3 / 2, 128);
  FrameView view;
  std::string why;
  EXPECT_FALSE(MakeFrameView(PixelFormat::kNv12, buffer.data(), buffer.size(), 641, 480, 0, &view, &why));
  EXPECT_EQ(why, "nv12 frame: width and height must be even and > 0, got 641x480");
  EXPECT_FALSE(MakeFrameView(PixelFormat::kNv12, buffer.data(), buffer.size() - 1, 640, 480, 0, &view, &why));
  EXPECT_EQ(why, "nv12 frame: buffer has 460799 bytes, 640x480 with stride 640 needs 460800");
  EXPECT_FALSE(MakeFrameView(PixelFormat::kI420, buffer.data(), buffer.size(), 640, 480, 600, &view, &why));
  EXPECT_EQ(why, "i420 frame: stride 600 is below the row's 640 bytes for width 640");
  EXPECT_FALSE(MakeFrameView(PixelFormat::kBgr, buffer.data(), buffer.size(), 640, 480, 0, &view, &why));
  EXPECT_NE(why.find("bgr frame: buffer has 460800 bytes"), std::string::npos) << why;
  EXPECT_FALSE(MakeFrameView(PixelFormat::kNv12, nullptr, 0, 640, 480, 0, &view, &why));
  EXPECT_EQ(why, "nv12 frame: buffer is null");

  std::optional<MarkerDetector> detector = MarkerDetector::Create(DefaultColorClasses(), {}, nullptr);
  ASSERT_TRUE(detector);
  FrameView hand_made;  // a view built by hand: zero size, null planes
  std::vector<MarkerDetection> out(3);
  EXPECT_FALSE(detector->Detect(hand_made, &out, &why));
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(why, "nv12 frame: width and height must be even and > 0, got 0x0");
  hand_made.width = 64, hand_made.height = 64, hand_made.plane[0] = hand_made.plane[1] = buffer.data();
  hand_made.stride[0] = 32, hand_made.stride[1] = 64;
  EXPECT_FALSE(detector->Detect(hand_made, &out, &why));
  EXPECT_EQ(why, "nv12 frame: stride of plane 0 is 32 bytes, below the row's 64");

  EXPECT_FALSE(detector->SetThresholds(-1, 100, 0.5, &why));
  EXPECT_EQ(why, "min_area_px: -1.000000 is below 0");
  EXPECT_FALSE(detector->SetThresholds(10, 100, 1.5, &why));
  EXPECT_EQ(why, "min_quality: 1.500000 is outside [0, 1]");
  EXPECT_FALSE(MarkerDetector::Create({}, {}, &why));
  EXPECT_EQ(why, "color_classes: no colour class to detect");
  std::vector<MarkerColorClass> bad = DefaultColorClasses();
  bad[2].min_saturation = 1.5;
  EXPECT_FALSE(MarkerDetector::Create(bad, {}, &why));
  EXPECT_EQ(why, "color_classes[2].min_saturation: 1.500000 is outside [0, 1]");
  // A frame full of colour: every candidate beyond max_candidates is counted, none refined past it.
  MarkerDetectorOptions few;
  few.max_candidates = 2;
  std::optional<MarkerDetector> limited = MarkerDetector::Create(DefaultColorClasses(), few, nullptr);
  std::vector<SyntheticDisc> discs;
  for (int k = 0; k < 5; ++k) {
    discs.push_back({});
    discs.back().x = 60 + 100 * k, discs.back().y = 200, discs.back().radius_px = 10 + k;
    testing::ClassColour(k, discs.back().rgb);
  }
  EXPECT_EQ(Detect(*limited, ToNv12(testing::DrawDiscs(640, 480, discs, 3), 640, 480), 640, 480).size(), 2u);
  EXPECT_EQ(limited->last_stats().rejects.over_limit, 3);
}

// The pattern detector runs on the Y plane in place, finds the 4 × 11 grid, and runs on every Nth frame.
TEST(EdgePatternDetector, FindsTheGridOnTheYPlaneEveryNthFrame) {
  const int w = 960, h = 720;
  const std::vector<uint8_t> nv12 = ToNv12(testing::DrawCircleGrid(w, h, 11, 4, 40, 26, 300, 150, 4), w, h);
  FrameView view;
  std::string why;
  ASSERT_TRUE(MakeFrameView(PixelFormat::kNv12, nv12.data(), nv12.size(), w, h, 0, &view, &why)) << why;
  cv::Mat scratch;
  EXPECT_EQ(EdgePatternDetector::GreyOf(view, &scratch).data, nv12.data());  // no copy
  CalibrationPattern pattern;
  pattern.rows = 11, pattern.cols = 4, pattern.spacing_m = 0.02, pattern.circle_diameter_m = 0.013;
  EdgePatternDetector detector(pattern, {}, 3);
  const PatternDetection d = detector.Detect(view);
  ASSERT_TRUE(d.found) << d.message;
  ASSERT_EQ(d.image_points.size(), 44u);
  // Point ids are object points (row-major): their pixels are the drawn centres up to the grid's orientation.
  double best = 1e9;
  for (const Eigen::Vector2d& p : d.image_points) best = std::min(best, std::hypot(p.x() - 300, p.y() - 150));
  EXPECT_LT(best, 0.1);
  EXPECT_TRUE(detector.Due(0));
  EXPECT_FALSE(detector.Due(1));
  EXPECT_TRUE(detector.Due(3));
  detector.SetEveryNthFrame(0);  // 0 = every frame, as SetMode
  EXPECT_TRUE(detector.Due(7));
  FrameView bad;
  EXPECT_FALSE(detector.Detect(bad).found);
  EXPECT_EQ(detector.Detect(bad).message, "nv12 frame: width and height must be even and > 0, got 0x0");
}

}  // namespace
}  // namespace lightcap::edge
