// Tests of the witness renderer: exact circle centroids, sphere silhouettes, marker colours, noise, ray map.
#include "sim/render/witness_renderer.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "sim/render/srgb.h"
#include "tests/sim/render/render_test_scenes.h"
#include "tests/testing/test_support.h"

namespace lightcap::sim {
namespace {

using testing::AcirclesPattern;
using testing::MildWitness;
using testing::PatternPose;
using testing::StrongWitness;

constexpr double kDeg = std::numbers::pi / 180.0;
// Issue 3: "rendered circle centroids lie within 0.02 px of the projected centres (with no noise)".
constexpr double kIssueCentroidTolerancePx = 0.02;

const PixelRayMap& MapOf(const CameraIntrinsics& camera) { return *CachedPixelRayMap(camera); }

// A pose of the board and whether the issue's criterion (rendered centroid vs projected centre) applies there:
// it applies where the true bias between a projected disc's centroid and the projection of its centre is small.
struct BoardCase {
  const char* name;
  bool strong_camera;
  Eigen::Vector3d centre_cam;
  Eigen::Vector3d aa;
  bool issue_pose;
};

struct CentroidErrors {
  double render = 0;      // rendered (linear-intensity weights) vs exact projected region, max over circles
  double render_raw = 0;  // rendered (255 − I on the delivered DN, sRGB-encoded or linear) vs exact region
  double bias = 0;        // exact projected region vs projected centre
  double issue = 0;       // rendered (linear-intensity weights) vs projected centre: the issue's criterion
  std::vector<Eigen::Vector2d> centroids;  // rendered, linear-intensity weights, per circle
};

// Renders the board (white = 1.0, so white pixels are exactly 255, black print = 0) without noise and compares,
// for each of the 44 circles, (a) the intensity-weighted centroid of (255 − I) in a window around the circle —
// with I in linear intensity: the delivered DN for linear output, 255·decode(DN/255) for sRGB output — with
// (b) the centroid of the exact image of the disc — the polygon
// of 8192 boundary points through the forward Project (Green's theorem), independent of the renderer's inverse
// mapping — and (c) the projection of the disc's centre. (b) ≠ (c): perspective and distortion move the
// centroid of a projected disc off the projection of its centre (the "eccentricity" bias, ~f·r²·sin 2β/(2Z²)
// for a tilt β, ~0.1 px for these 30 mm circles at 1.2 m and 40°; distortion adds ~r²/8·∇²(distortion)).
// (255 − I) on the sRGB-encoded DN is also measured: gamma weights edge pixels non-linearly in their coverage,
// which moves the centroid by up to ~0.04 px depending on the disc's sub-pixel phase — a property of the
// encoding that a detector has to undo (decode to linear first), not an error of the rendered geometry.
CentroidErrors MeasureCentroids(const BoardCase& bc, const WitnessRenderOptions& options) {
  const CameraIntrinsics camera = bc.strong_camera ? StrongWitness() : MildWitness();
  const CalibrationPattern pattern = AcirclesPattern();
  PatternView view{pattern, PatternPose(pattern, bc.centre_cam, bc.aa)};
  view.board_rgb_linear = Eigen::Vector3d::Ones();
  view.print_rgb_linear = Eigen::Vector3d::Zero();
  WitnessSceneView scene;
  scene.pattern = view;
  const cv::Mat image = RenderWitnessFrame(MapOf(camera), Rigid3d::Identity(), scene, SensorNoise{}, 0, options);
  const Eigen::Matrix3d R = view.T_world_pattern.rotation.toRotationMatrix();
  CentroidErrors err;
  for (const Eigen::Vector3d& q : pattern.ObjectPoints()) {
    const Eigen::Vector3d c = view.T_world_pattern * q;
    const auto poly = testing::ProjectedDiscBoundary(camera, c, R.col(0), R.col(1), 0.5 * pattern.circle_diameter_m);
    Eigen::Vector2d exact;
    testing::PolygonAreaCentroid(poly, &exact);
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (const auto& p : poly) u0 = std::min(u0, p.x()), u1 = std::max(u1, p.x()), v0 = std::min(v0, p.y()), v1 = std::max(v1, p.y());
    const int x0 = static_cast<int>(std::floor(u0)) - 3, x1 = static_cast<int>(std::ceil(u1)) + 3;
    const int y0 = static_cast<int>(std::floor(v0)) - 3, y1 = static_cast<int>(std::ceil(v1)) + 3;
    const auto gray = [](const cv::Mat& m, int x, int y) { return static_cast<double>(m.at<cv::Vec3b>(y, x)[1]); };
    const Eigen::Vector2d raw = testing::WeightedCentroid(image, x0, y0, x1, y1, [&](const cv::Mat& m, int x, int y) {
      return 255.0 - gray(m, x, y);
    });
    const Eigen::Vector2d lin = testing::WeightedCentroid(image, x0, y0, x1, y1, [&](const cv::Mat& m, int x, int y) {
      const double v = gray(m, x, y) / 255.0;
      return 1.0 - (options.srgb_output ? SrgbDecode(v) : v);
    });
    const Eigen::Vector2d projected = *Project(camera, c);
    err.render = std::max(err.render, (lin - exact).norm());
    err.render_raw = std::max(err.render_raw, (raw - exact).norm());
    err.bias = std::max(err.bias, (exact - projected).norm());
    err.issue = std::max(err.issue, (lin - projected).norm());
    err.centroids.push_back(lin);
  }
  return err;
}

const BoardCase kBoardCases[] = {
    {"mild_fronto_centre_1.5m", false, {0.0, 0.0, 1.5}, {0, 0, 0}, true},
    {"mild_fronto_offaxis_1.8m", false, {-0.5, 0.25, 1.8}, {0, 0, 0}, true},
    {"strong_fronto_centre_2m", true, {0.05, -0.03, 2.0}, {0, 0, 0.3}, true},
    {"mild_tilt40_1.2m", false, {0.2, 0.1, 1.2}, {40 * kDeg, 0, 0}, false},
    {"strong_tilt35_corner", true, {-0.45, -0.22, 1.1}, {25 * kDeg, 25 * kDeg, 0.2}, false},
};

class CircleCentroids : public ::testing::TestWithParam<BoardCase> {};

// Exactness: the rendered centroid equals the exact projected region's centroid. Error budget: the ray map
// (≤ 2e-4 px), 8×8 supersampling of edge pixels (coverage quantised to 1/64 on a regular grid; measured
// ≤ 0.007 px worst over the grid, falling as 1/n: 0.002 px at 16×16) and 8-bit output (≤ 0.5/255 per edge
// pixel). The issue's 0.02 px is asserted; the measured figures are printed.
TEST_P(CircleCentroids, RenderedCentroidIsTheExactProjectedRegionCentroid) {
  const BoardCase& bc = GetParam();
  for (const bool srgb : {true, false}) {
    WitnessRenderOptions options;
    options.srgb_output = srgb;
    const CentroidErrors e = MeasureCentroids(bc, options);
    std::printf("%s (%s output): rendered−exact %.4f px (255−I on DN: %.4f px); bias exact−projected %.4f px; "
                "rendered−projected %.4f px\n",
                bc.name, srgb ? "sRGB" : "linear", e.render, e.render_raw, e.bias, e.issue);
    EXPECT_LE(e.render, kIssueCentroidTolerancePx) << bc.name;
    if (!srgb) {
      EXPECT_NEAR(e.render, e.render_raw, 1e-9);  // the same weights up to the factor 255
    }
    if (bc.issue_pose) {
      // Here the true bias is small, so the issue's criterion holds literally.
      EXPECT_LE(e.issue, kIssueCentroidTolerancePx) << bc.name << ": bias " << e.bias;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Poses, CircleCentroids, ::testing::ValuesIn(kBoardCases),
                         [](const ::testing::TestParamInfo<BoardCase>& param_info) {
                           std::string name = param_info.param.name;
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

// The fast path (sample bearings interpolated from the ray map) and the exact path (Unproject per sample)
// render the same image up to samples that lie within the ray map's error (≤ 2e-4 px) of an outline and so
// may flip: one flip changes a pixel by 255/64 ≈ 4 DN (linear output), and ~64·64·2e-4 ≈ 1 % of the edge
// pixels may have one. The centroids agree to 1e-3 px.
TEST(WitnessRenderer, FastPathMatchesExactUnproject) {
  const BoardCase bc = kBoardCases[4];
  const CameraIntrinsics camera = StrongWitness();
  const CalibrationPattern pattern = AcirclesPattern();
  WitnessSceneView scene;
  scene.pattern = PatternView{pattern, PatternPose(pattern, bc.centre_cam, bc.aa)};
  scene.markers.push_back({Eigen::Vector3d(-0.35, -0.1, 1.0), 0.04, {0.8, 0.05, 0.04}});
  WitnessRenderOptions fast, exact;
  fast.srgb_output = exact.srgb_output = false;
  exact.exact_unproject = true;
  const cv::Mat a = RenderWitnessFrame(MapOf(camera), Rigid3d::Identity(), scene, SensorNoise{}, 0, fast);
  const cv::Mat b = RenderWitnessFrame(MapOf(camera), Rigid3d::Identity(), scene, SensorNoise{}, 0, exact);
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  double max_diff;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  const int differing = cv::countNonZero(diff.reshape(1) > 0);
  std::printf("fast vs exact: %d channel values differ, by at most %.0f DN\n", differing, max_diff);
  EXPECT_LE(max_diff, 2 * 255.0 / 64 + 1);  // at most two flipped samples
  EXPECT_LE(differing, 3 * 200);            // 1 % of the ~44·150 + 2000 edge pixels, 3 channels
  const CentroidErrors ef = MeasureCentroids(bc, fast), ee = MeasureCentroids(bc, exact);
  ASSERT_EQ(ef.centroids.size(), ee.centroids.size());
  for (size_t i = 0; i < ef.centroids.size(); ++i) EXPECT_LT((ef.centroids[i] - ee.centroids[i]).norm(), 1e-3) << i;
}

// PixelRayMap::Bearing reprojects onto the asked pixel position within the documented bound.
TEST(PixelRayMap, InterpolatedBearingsReprojectWithinBound) {
  std::mt19937_64 rng = lightcap::testing::TestRng();
  for (const CameraIntrinsics& camera : {MildWitness(), StrongWitness()}) {
    for (const int step : {1, 2}) {
      const PixelRayMap map = PixelRayMap::Build(camera, step);
      std::uniform_real_distribution<double> u(-0.5, camera.width - 0.5), v(-0.5, camera.height - 0.5);
      double worst = 0;
      for (int k = 0; k < 20000; ++k) {
        const Eigen::Vector2d uv(u(rng), v(rng));
        Eigen::Vector3d b;
        ASSERT_TRUE(map.Bearing(uv.x(), uv.y(), &b));
        worst = std::max(worst, (*Project(camera, b) - uv).norm());
      }
      std::printf("k1 = %.3f, step %d: worst reprojection %.2e px\n", camera.params[4], step, worst);
      EXPECT_LE(worst, step == 1 ? 2e-4 : 5e-4) << "k1 " << camera.params[4] << " step " << step;
    }
  }
}

// A sphere's rendered footprint is the exact image of the sphere: Σ coverage equals the area of the projected
// silhouette (the tangent cone's boundary through the forward Project) within 4σ of the supersampling error.
TEST(WitnessRenderer, SphereSilhouetteIsTheImageOfTheSphere) {
  const CameraIntrinsics camera = StrongWitness();
  WitnessSceneView scene;
  scene.background.level = 0;
  scene.ambient = 1.0;
  scene.diffuse = 0.0;
  const Eigen::Vector3d centre(-0.55, 0.28, 1.2);  // towards a corner: perspective and distortion stretch it
  const double radius = 0.03;
  scene.markers.push_back({centre, 2 * radius, {1.0, 1.0, 1.0}});
  WitnessRenderOptions options;
  options.srgb_output = false;  // DN = 255·coverage
  const cv::Mat image = RenderWitnessFrame(MapOf(camera), Rigid3d::Identity(), scene, SensorNoise{}, 0, options);
  double area = 0;
  int edge_pixels = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const int g = image.at<cv::Vec3b>(y, x)[1];
      area += g / 255.0;
      edge_pixels += g > 0 && g < 255;
    }
  }
  const double dist = centre.norm(), alpha = std::asin(radius / dist);
  const Eigen::Vector3d axis = centre / dist, e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  std::vector<Eigen::Vector2d> poly;
  for (int k = 0; k < 8192; ++k) {
    const double phi = 2 * std::numbers::pi * k / 8192;
    poly.push_back(*Project(camera, std::cos(alpha) * axis + std::sin(alpha) * (std::cos(phi) * e1 + std::sin(phi) * e2)));
  }
  const double exact = testing::PolygonAreaCentroid(poly, nullptr);
  // Per edge pixel: coverage error ≤ 1/8 (one row of 8 samples), σ ≤ 1/(8√3); plus ≤ 0.5/255 rounding.
  const double sigma = std::sqrt(static_cast<double>(edge_pixels)) * (1.0 / (8 * std::sqrt(3.0)) + 0.5 / 255 / std::sqrt(3.0));
  std::printf("silhouette: rendered %.3f px², exact %.3f px², %d edge pixels, 4σ = %.3f px²\n", area, exact, edge_pixels,
              4 * sigma);
  EXPECT_NEAR(area, exact, 4 * sigma);
}

// Marker colours classify correctly: red, green, blue and yellow spheres (rgb_linear as in
// docs/examples/studio.yaml, yellow added), shaded and noisy, converted BGR → HSV like the edge detector
// (OpenCV's COLOR_BGR2HSV_FULL on the delivered sRGB frame): every interior pixel is in its own class and in no
// other.
TEST(WitnessRenderer, MarkerColoursClassify) {
  auto cls = [](const char* name, double h0, double h1, double s, double v, Eigen::Vector3d rgb) {
    MarkerColorClass c;
    c.name = name;
    c.hue_min_rad = h0 * kDeg;
    c.hue_max_rad = h1 * kDeg;
    c.min_saturation = s;
    c.min_value = v;
    c.rgb_linear = rgb;
    return c;
  };
  const std::vector<MarkerColorClass> classes = {
      cls("red", 340, 20, 0.5, 0.25, {0.8, 0.05, 0.04}), cls("yellow", 40, 75, 0.5, 0.25, {0.75, 0.6, 0.04}),
      cls("green", 90, 150, 0.45, 0.2, {0.05, 0.6, 0.08}), cls("blue", 200, 260, 0.45, 0.2, {0.04, 0.1, 0.75})};
  const CameraIntrinsics camera = MildWitness();
  const CalibrationPattern pattern = AcirclesPattern();
  WitnessSceneView scene;
  scene.pattern = PatternView{pattern, PatternPose(pattern, {0.0, 0.0, 2.5}, {0.3, 0.2, 0})};
  for (size_t k = 0; k < classes.size(); ++k) {
    scene.markers.push_back({Eigen::Vector3d(-0.3 + 0.2 * k, 0.05 * k, 1.6), 0.04, *classes[k].rgb_linear});
  }
  const cv::Mat image = RenderWitnessFrame(MapOf(camera), Rigid3d::Identity(), scene, SensorNoise{2.0, 0.05}, 7);
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV_FULL);
  for (size_t k = 0; k < classes.size(); ++k) {
    // Interior: pixels whose 3×3 neighbourhood is fully inside the silhouette (rendered alone, as a mask).
    WitnessSceneView mask_scene;
    mask_scene.background.level = 0;
    mask_scene.ambient = 1;
    mask_scene.diffuse = 0;
    mask_scene.markers.push_back({scene.markers[k].center_world, 0.04, {1, 1, 1}});
    WitnessRenderOptions lin;
    lin.srgb_output = false;
    cv::Mat mask = RenderWitnessFrame(MapOf(camera), Rigid3d::Identity(), mask_scene, SensorNoise{}, 0, lin);
    cv::extractChannel(mask, mask, 1);
    cv::erode(mask, mask, cv::Mat::ones(3, 3, CV_8U));
    int interior = 0, right = 0, wrong = 0;
    for (int y = 0; y < mask.rows; ++y) {
      for (int x = 0; x < mask.cols; ++x) {
        if (mask.at<uint8_t>(y, x) != 255) continue;
        ++interior;
        const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
        const double hue = p[0] * 2 * std::numbers::pi / 256, sat = p[1] / 255.0, val = p[2] / 255.0;
        for (size_t m = 0; m < classes.size(); ++m) {
          const bool in = classes[m].Contains(hue, sat, val);
          if (m == k) right += in;
          if (m != k) wrong += in;
        }
      }
    }
    EXPECT_GT(interior, 200) << classes[k].name;
    EXPECT_EQ(right, interior) << classes[k].name;
    EXPECT_EQ(wrong, 0) << classes[k].name;
  }
}

// Same seed → identical bytes; another seed → other noise; the noise has the configured σ.
TEST(WitnessRenderer, NoiseIsDeterministicAndHasTheConfiguredSigma) {
  const CameraIntrinsics camera = MildWitness();
  const CalibrationPattern pattern = AcirclesPattern();
  WitnessSceneView scene;
  scene.pattern = PatternView{pattern, PatternPose(pattern, {0.1, 0.0, 1.5}, {0.2, 0, 0})};
  scene.markers.push_back({Eigen::Vector3d(0.3, 0.1, 1.2), 0.04, {0.05, 0.6, 0.08}});
  const double sigma = 2.0;
  const cv::Mat clean = RenderWitnessFrame(camera, Rigid3d::Identity(), scene, SensorNoise{}, 0);
  const cv::Mat a = RenderWitnessFrame(camera, Rigid3d::Identity(), scene, SensorNoise{sigma, 0}, 42);
  const cv::Mat b = RenderWitnessFrame(camera, Rigid3d::Identity(), scene, SensorNoise{sigma, 0}, 42);
  const cv::Mat c = RenderWitnessFrame(camera, Rigid3d::Identity(), scene, SensorNoise{sigma, 0}, 43);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.5 * a.total() * a.channels());
  // Statistics of (seed 42 − seed 43) where nothing clips (8 < clean < 247): mean 0, variance 2·(σ² + 1/12)
  // (noise plus the rounding of each image); n ≈ 6e6 samples: the mean's standard error is 1.2e-3 DN, the
  // standard deviation's 0.1 %, so 5 standard errors and 2 % are generous and still catch a wrong σ.
  double s = 0, s2 = 0, n = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols * 3; ++x) {
      const int v0 = clean.ptr<uint8_t>(y)[x];
      if (v0 < 8 || v0 > 247) continue;
      const double d = a.ptr<uint8_t>(y)[x] - c.ptr<uint8_t>(y)[x];
      s += d, s2 += d * d, n += 1;
    }
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * std::sqrt(2 * sigma * sigma / n));
  EXPECT_NEAR(sd / std::sqrt(2.0), std::sqrt(sigma * sigma + 1.0 / 12), 0.02 * sigma);
}

// The print is on the board's −z face only (CalibrationPattern::PrintedFaceNormal): turned by π about its x axis,
// so that the camera looks at its back, the board is one uniform white (no circle shows through, as on a real
// printed board; a print seen from behind would be detected mirrored and spoil a calibration).
TEST(WitnessRenderer, BoardSeenFromBehindIsBlank) {
  const CameraIntrinsics camera = MildWitness();
  const CalibrationPattern pattern = AcirclesPattern();
  for (const bool back : {false, true}) {
    WitnessSceneView scene;
    scene.pattern = PatternView{pattern, PatternPose(pattern, {0.0, 0.0, 1.4}, {back ? M_PI : 0.0, 0.2, 0})};
    const cv::Mat image = RenderWitnessFrame(camera, Rigid3d::Identity(), scene, SensorNoise{}, 0);
    cv::Mat gray;
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    // Grey levels at the images of the circle centres and half way between neighbours of a row.
    const std::vector<Eigen::Vector3d> points = pattern.ObjectPoints();
    int lo = 255, hi = 0;
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      for (const Eigen::Vector3d& p : {points[i], Eigen::Vector3d(0.5 * (points[i] + points[i + 1]))}) {
        const Eigen::Vector2d uv = *Project(camera, scene.pattern->T_world_pattern * p);
        const int v = gray.at<uint8_t>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x())));
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    SCOPED_TRACE(back ? "back" : "front");
    if (back) {
      EXPECT_LE(hi - lo, 1);  // uniform white, to rounding
      EXPECT_GT(lo, 150);
    } else {
      EXPECT_LT(lo, 100);  // the print shows
      EXPECT_GT(hi, 150);
    }
  }
}

// OpenCV's own detectors find the rendered patterns where the models put them (an independent check of
// orientation, numbering and geometry): cv::findCirclesGrid on the asymmetric grid (its SimpleBlobDetector
// centres are moments of binarised blobs, good to ~0.1 px, hence the 0.25 px bound) and
// cv::findChessboardCorners + cornerSubPix on a chessboard (cornerSubPix itself is off by 0.05–0.1 px RMS on
// sharp synthetic corners: it is, identically, on the independent drawing of the next test; hence 0.15 px).
TEST(WitnessRenderer, OpenCvDetectorsFindThePatternsWhereTheModelsPutThem) {
  const CameraIntrinsics camera = MildWitness();
  for (const bool chessboard : {false, true}) {
    CalibrationPattern pattern = AcirclesPattern();
    if (chessboard) {
      pattern.kind = PatternKind::kChessboard;
      pattern.rows = 6;
      pattern.cols = 9;
      pattern.spacing_m = 0.04;
      pattern.circle_diameter_m = 0;
    }
    WitnessSceneView scene;
    scene.pattern = PatternView{pattern, PatternPose(pattern, {0.1, -0.05, 1.4}, {0.25, -0.2, 0.1})};
    const cv::Mat image = RenderWitnessFrame(camera, Rigid3d::Identity(), scene, SensorNoise{1.0, 0}, 11);
    cv::Mat gray;
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> found;
    bool ok;
    if (chessboard) {
      ok = cv::findChessboardCorners(gray, pattern.PatternSize(), found);
      if (ok) {
        cv::cornerSubPix(gray, found, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
      }
    } else {
      ok = cv::findCirclesGrid(gray, pattern.PatternSize(), found, cv::CALIB_CB_ASYMMETRIC_GRID);
    }
    ASSERT_TRUE(ok) << (chessboard ? "chessboard" : "circles");
    const std::vector<Eigen::Vector3d> points = pattern.ObjectPoints();
    ASSERT_EQ(found.size(), points.size());
    // The detectors may number a symmetric chessboard from either end; take the better of the two orders.
    double best = 1e9;
    for (const bool reversed : {false, true}) {
      double sum2 = 0;
      for (size_t i = 0; i < points.size(); ++i) {
        const cv::Point2f f = found[reversed ? points.size() - 1 - i : i];
        const Eigen::Vector2d uv = *Project(camera, scene.pattern->T_world_pattern * points[i]);
        sum2 += (Eigen::Vector2d(f.x, f.y) - uv).squaredNorm();
      }
      best = std::min(best, std::sqrt(sum2 / points.size()));
    }
    std::printf("%s: OpenCV detector vs projected points, RMS %.4f px\n", chessboard ? "chessboard" : "circles", best);
    EXPECT_LT(best, chessboard ? 0.15 : 0.25);
  }
}

// A fronto-parallel chessboard seen by a distortion-free camera has axis-aligned square edges; drawn by OpenCV
// (cv::rectangle) at 16× resolution with its edges rounded to 1/16 px and area-averaged down (INTER_AREA), it
// has exactly the coverage that 16 × 16 point samples give: the renderer must agree to rounding (1 DN).
TEST(WitnessRenderer, ChessboardMatchesAnIndependentSupersampledDrawing) {
  const CameraIntrinsics camera{PinholeBrownConrady{}, 640, 480, {700, 700, 320.3, 240.2, 0, 0, 0, 0, 0}};
  CalibrationPattern pattern;
  pattern.kind = PatternKind::kChessboard;
  pattern.rows = 6;
  pattern.cols = 9;
  pattern.spacing_m = 0.04;
  WitnessSceneView scene;
  scene.pattern = PatternView{pattern, PatternPose(pattern, {0.0123, -0.0071, 1.4}, Eigen::Vector3d::Zero())};
  scene.pattern->board_rgb_linear = Eigen::Vector3d::Ones();
  scene.pattern->print_rgb_linear = Eigen::Vector3d::Zero();
  WitnessRenderOptions options;
  options.srgb_output = false;
  options.supersampling = 16;
  const cv::Mat image = RenderWitnessFrame(camera, Rigid3d::Identity(), scene, SensorNoise{}, 0, options);
  cv::Mat gray;
  cv::extractChannel(image, gray, 1);
  const int S = 16;
  const double step = 700 * 0.04 / 1.4;  // pixels per square
  const Eigen::Vector2d origin = *Project(camera, scene.pattern->T_world_pattern * Eigen::Vector3d::Zero());
  cv::Mat big(camera.height * S, camera.width * S, CV_8U, cv::Scalar(255));
  for (int i = -1; i < pattern.rows; ++i) {
    for (int j = -1; j < pattern.cols; ++j) {
      if (((i + j) & 1) != 0) continue;  // square (−1, −1) is black, as studio.h's corner numbering implies
      const double x0 = origin.x() + j * step, y0 = origin.y() + i * step;
      const auto at = [&](double v) { return static_cast<int>(std::lround((v + 0.5) * S)); };
      cv::rectangle(big, cv::Point(at(x0), at(y0)), cv::Point(at(x0 + step) - 1, at(y0 + step) - 1), cv::Scalar(0),
                    cv::FILLED);
    }
  }
  cv::Mat reference;
  cv::resize(big, reference, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  // Compare over the printed squares (the board margin and the background beyond differ by design).
  const cv::Rect squares(static_cast<int>(std::ceil(origin.x() - step)), static_cast<int>(std::ceil(origin.y() - step)),
                         static_cast<int>((pattern.cols + 1) * step) - 1, static_cast<int>((pattern.rows + 1) * step) - 1);
  cv::Mat diff;
  cv::absdiff(gray(squares), reference(squares), diff);
  double max_diff;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0);
}

TEST(WitnessRenderer, RejectsBadArguments) {
  CameraIntrinsics bad = MildWitness();
  bad.params.pop_back();
  EXPECT_THROW(RenderWitnessFrame(bad, Rigid3d::Identity(), WitnessSceneView{}, SensorNoise{}, 0), std::invalid_argument);
  WitnessRenderOptions options;
  options.supersampling = 0;
  EXPECT_THROW(RenderWitnessFrame(MildWitness(), Rigid3d::Identity(), WitnessSceneView{}, SensorNoise{}, 0, options),
               std::invalid_argument);
}

}  // namespace
}  // namespace lightcap::sim
