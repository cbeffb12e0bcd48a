// Tests of the probe renderer: blob sums equal the requested brightness (also through .exr/.hdr), exact
// silhouettes past 90°, the image circle, the panorama axes, Poly Haven panoramas, determinism.
#include "sim/render/probe_renderer.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

#include "sim/render/fisheye_inverse.h"
#include "sim/render/hdr_io.h"
#include "tests/sim/render/render_test_scenes.h"
#include "tests/testing/test_support.h"

namespace lightcap::sim {
namespace {

using testing::SmallProbe;
using testing::SumRect;

constexpr double kDeg = std::numbers::pi / 180.0;
// Issue 3: "blob brightness sums in rendered HDR probes match the model within 0.5 %".
constexpr double kIssueBlobTolerance = 0.005;

struct LampCase {
  const char* name;
  double theta_deg;  // off the optical axis
  double radius_m;
};

// A lamp at 2 m, θ off the probe's axis (camera = world), azimuth 30° in the image.
Eigen::Vector3d LampCentre(double theta_deg) {
  const double t = theta_deg * kDeg, psi = 30 * kDeg;
  return 2.0 * Eigen::Vector3d(std::sin(t) * std::cos(psi), std::sin(t) * std::sin(psi), std::cos(t));
}

class BlobSums : public ::testing::TestWithParam<LampCase> {};

// The blob sums to B in every channel (float accumulation: ~1e-7 relative), and after write + read through
// OpenEXR (32-bit float: lossless) and Radiance .hdr (RGBE, dithered: unbiased, ~step/√(6N) on a sum of N
// pixels, see hdr_io.h) still within the issue's 0.5 %.
TEST_P(BlobSums, MatchRequestedBrightnessAlsoThroughHdrFiles) {
  const LampCase& lc = GetParam();
  const CameraIntrinsics camera = SmallProbe();
  LampEmitter lamp;
  lamp.center_world = LampCentre(lc.theta_deg);
  lamp.radius_m = lc.radius_m;
  lamp.brightness = 123.456;
  lamp.rgb_weight = Eigen::Vector3d(1.0, 0.8, 0.55);  // tungsten-like: R, G, B
  std::vector<ProbeLampStats> stats;
  const cv::Mat image = RenderProbeHdr(camera, Rigid3d::Identity(), {lamp}, ProbeEnvironment{}, SensorNoise{}, 0, {}, &stats);
  ASSERT_EQ(stats.size(), 1u);
  ASSERT_TRUE(stats[0].in_view);
  EXPECT_DOUBLE_EQ(stats[0].visible_fraction, 1.0);
  const cv::Rect all(0, 0, image.cols, image.rows);
  const cv::Vec3d expected(lamp.brightness * 0.55, lamp.brightness * 0.8, lamp.brightness * 1.0);  // B, G, R
  const cv::Vec3d sum = SumRect(image, all);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c], expected[c], 1e-6 * expected[c]) << "channel " << c;

  const auto dir = lightcap::testing::ScratchDir();
  for (const char* ext : {".exr", ".hdr"}) {
    const auto path = dir / (std::string("probe") + ext);
    std::string why;
    ASSERT_TRUE(WriteRadianceHdr(path, image, &why)) << why;
    const cv::Mat back = ReadRadianceHdr(path, &why);
    ASSERT_FALSE(back.empty()) << why;
    const cv::Vec3d s = SumRect(back, all);
    for (int c = 0; c < 3; ++c) {
      const double rel = std::abs(s[c] / expected[c] - 1.0);
      std::printf("%s %s channel %d: relative blob-sum error %.2e (coverage %.1f px)\n", lc.name, ext, c, rel,
                  stats[0].coverage_px);
      EXPECT_LE(rel, std::string(ext) == ".exr" ? 1e-6 : kIssueBlobTolerance) << ext << " channel " << c;
    }
  }
  std::filesystem::remove_all(dir);
}

const LampCase kLampCases[] = {
    {"on_axis_r5cm", 0.0, 0.05}, {"on_axis_r10cm", 2.0, 0.10}, {"theta45_r8cm", 45.0, 0.08},
    {"theta100_r5cm", 100.0, 0.05}, {"theta100_r10cm", 100.0, 0.10},
};
INSTANTIATE_TEST_SUITE_P(Lamps, BlobSums, ::testing::ValuesIn(kLampCases),
                         [](const ::testing::TestParamInfo<LampCase>& param_info) { return std::string(param_info.param.name); });

// The footprint is the exact image of the sphere, also past 90°: Σ coverage equals the area of the projected
// silhouette (tangent cone through the forward Project) within 4σ of the supersampling error.
TEST(ProbeRenderer, FootprintIsTheExactImageOfTheSphere) {
  const CameraIntrinsics camera = SmallProbe();
  for (const double theta : {0.0, 60.0, 100.0}) {
    LampEmitter lamp;
    lamp.center_world = LampCentre(theta);
    lamp.radius_m = 0.1;
    lamp.brightness = 1.0;
    std::vector<ProbeLampStats> stats;
    const cv::Mat image = RenderProbeHdr(camera, Rigid3d::Identity(), {lamp}, ProbeEnvironment{}, SensorNoise{}, 0, {}, &stats);
    const Eigen::Vector3d c = lamp.center_world;
    const double alpha = std::asin(lamp.radius_m / c.norm());
    const Eigen::Vector3d axis = c.normalized(), e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
    std::vector<Eigen::Vector2d> poly;
    for (int k = 0; k < 8192; ++k) {
      const double phi = 2 * std::numbers::pi * k / 8192;
      poly.push_back(*Project(camera, std::cos(alpha) * axis + std::sin(alpha) * (std::cos(phi) * e1 + std::sin(phi) * e2)));
    }
    Eigen::Vector2d centroid;
    const double exact = testing::PolygonAreaCentroid(poly, &centroid);
    int edge = 0;
    const float full = static_cast<float>(stats[0].pixel_radiance);
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const float v = image.at<cv::Vec3f>(y, x)[1];
        edge += v > 0 && v < 0.999f * full;
      }
    }
    const double sigma = std::sqrt(static_cast<double>(edge)) / (8 * std::sqrt(3.0));
    std::printf("θ = %.0f°: coverage %.3f px², exact %.3f px² (4σ = %.3f); centroid off by %.4f px\n", theta,
                stats[0].coverage_px, exact, 4 * sigma, (stats[0].centroid_px - centroid).norm());
    EXPECT_NEAR(stats[0].coverage_px, exact, 4 * sigma) << theta;
    EXPECT_LE((stats[0].centroid_px - centroid).norm(), 0.02) << theta;
  }
}

// The environment is occluded, not added, behind a lamp: the lamp adds B minus at most the environment of its
// window.
TEST(ProbeRenderer, LampOccludesTheEnvironment) {
  const CameraIntrinsics camera = SmallProbe();
  LampEmitter lamp;
  lamp.center_world = LampCentre(70);
  lamp.radius_m = 0.08;
  lamp.brightness = 50.0;
  std::vector<ProbeLampStats> stats;
  RenderProbeHdr(camera, Rigid3d::Identity(), {lamp}, ProbeEnvironment{}, SensorNoise{}, 0, {}, &stats);
  ProbeEnvironment env;  // ~1e-3 of the lamp's pixel radiance, as ProbeEnvironment advises
  const double k = stats[0].pixel_radiance;
  env.zenith_rgb = Eigen::Vector3d(0.8, 0.9, 1.0) * 1e-3 * k;
  env.horizon_rgb = Eigen::Vector3d(1.0, 0.95, 0.9) * 1.5e-3 * k;
  env.floor_rgb = Eigen::Vector3d(0.5, 0.45, 0.4) * 1e-3 * k;
  env.wall_variation = 0.3;
  const cv::Mat with = RenderProbeHdr(camera, Rigid3d::Identity(), {lamp}, env, SensorNoise{}, 0);
  const cv::Mat without = RenderProbeHdr(camera, Rigid3d::Identity(), {}, env, SensorNoise{}, 0);
  const cv::Rect box(stats[0].x0, stats[0].y0, stats[0].x1 - stats[0].x0 + 1, stats[0].y1 - stats[0].y0 + 1);
  const cv::Vec3d sw = SumRect(with, box), so = SumRect(without, box);
  for (int c = 0; c < 3; ++c) {
    const double added = sw[c] - so[c];
    EXPECT_LE(added, lamp.brightness * (1 + 1e-6));
    EXPECT_GE(added, lamp.brightness - so[c] - 1e-6 * lamp.brightness);
  }
}

// Pixels whose ray lies beyond the image circle are exactly 0; inside, the environment is there.
TEST(ProbeRenderer, OutsideTheImageCircleIsZero) {
  const CameraIntrinsics camera = SmallProbe();
  ProbeEnvironment env;
  env.zenith_rgb = env.horizon_rgb = env.floor_rgb = Eigen::Vector3d(1e-3, 1e-3, 1e-3);
  ProbeRenderOptions options;
  options.max_field_angle_rad = 95 * kDeg;
  const cv::Mat image = RenderProbeHdr(camera, Rigid3d::Identity(), {}, env, SensorNoise{1e-5, 0}, 3, options);
  const double* p = camera.params.data();
  const double limit = KannalaBrandt::ThetaD(p, 95 * kDeg);
  int inside = 0, outside = 0;
  for (int y = 0; y < image.rows; y += 3) {
    for (int x = 0; x < image.cols; x += 3) {
      const double td = std::hypot((x - p[2]) / p[0], (y - p[3]) / p[1]);
      const cv::Vec3f v = image.at<cv::Vec3f>(y, x);
      if (td >= limit) {
        ++outside;
        EXPECT_EQ(v, cv::Vec3f(0, 0, 0)) << x << "," << y;
      } else {
        ++inside;
        EXPECT_NE(v, cv::Vec3f(0, 0, 0)) << x << "," << y;
      }
    }
  }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 1000);
}

// DESIGN §2.4–2.5 on a worked example: lamp at (0, 0, 3) pointing down, probe at (1, 0, 1) looking up.
TEST(ProbeRenderer, LampBlobBrightnessFollowsThePaperModel) {
  SpotLampModel lamp;
  lamp.position_world = Eigen::Vector3d(0, 0, 3);
  lamp.direction_world = Eigen::Vector3d(0, 0, -1);
  lamp.k1 = -2000;
  lamp.k2 = 1000;
  const double alpha = -0.12;
  const Rigid3d T_world_cam(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 1));  // optical axis = world +Z
  const double phi = std::atan(0.5), theta = std::atan(0.5);  // both angles of the (1, 0, −2) offset
  const double expected = (lamp.k1 * phi * phi + lamp.k2) * (alpha * theta * theta + 1) / 5.0;
  EXPECT_NEAR(LampBlobBrightness(lamp, T_world_cam, alpha), expected, 1e-12 * expected);
  EXPECT_NEAR(LampBlobBrightness(lamp.k1, lamp.k2, phi, theta, std::sqrt(5.0), alpha), expected, 1e-12 * expected);
  // Past the cut-off φ0 = √(k2/−k1) = 0.707 rad the lamp is dark.
  const Rigid3d far(Eigen::Quaterniond::Identity(), Eigen::Vector3d(3, 0, 1));  // φ = atan(1.5) = 0.98 rad
  EXPECT_EQ(LampBlobBrightness(lamp, far, alpha), 0.0);
}

// The panorama convention: the centre column faces +X, a quarter to the left +Y, row 0 the zenith; a bright
// spot in a synthetic panorama lands on the fisheye pixel that Project gives for its direction.
TEST(ProbeRenderer, PanoramaAxesConvention) {
  const int W = 512, H = 256;
  EXPECT_LT((DirectionOfPanoramaPixel(W / 2 - 0.5, H / 2 - 0.5, W, H) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((DirectionOfPanoramaPixel(W / 4 - 0.5, H / 2 - 0.5, W, H) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_GT(DirectionOfPanoramaPixel(100, 0, W, H).z(), 0.99);
  const Eigen::Vector2d cr = PanoramaPixelOfDirection(DirectionOfPanoramaPixel(123.25, 77.5, W, H), W, H);
  EXPECT_NEAR(cr.x(), 123.25, 1e-9);
  EXPECT_NEAR(cr.y(), 77.5, 1e-9);

  cv::Mat pano(H, W, CV_32FC3, cv::Scalar(0, 0, 0));
  const int sc = 300, sr = 90;  // a 3×3 spot
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) pano.at<cv::Vec3f>(sr + dy, sc + dx) = cv::Vec3f(1, 1, 1);
  }
  // Probe looking at the horizon along +Y (camera z = world Y), camera y = world −Z (down), x = world X... and
  // tilted: any pose works, this one puts the spot off-centre.
  Eigen::Matrix3d R_world_cam;
  R_world_cam.col(0) = Eigen::Vector3d(1, 0, 0);
  R_world_cam.col(1) = Eigen::Vector3d(0, 0, -1);
  R_world_cam.col(2) = Eigen::Vector3d(0, 1, 0);
  const Rigid3d T_world_cam(Eigen::Quaterniond(R_world_cam), Eigen::Vector3d(0.5, -1, 1.2));
  const CameraIntrinsics camera = SmallProbe();
  const cv::Mat view = RenderProbeFromPanorama(camera, T_world_cam, pano);
  cv::Mat gray;
  cv::extractChannel(view, gray, 1);
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < gray.rows; ++y) {
    for (int x = 0; x < gray.cols; ++x) {
      const double v = gray.at<float>(y, x);
      sum += v, sx += v * x, sy += v * y;
    }
  }
  ASSERT_GT(sum, 0);
  const Eigen::Vector3d d = DirectionOfPanoramaPixel(sc, sr, W, H);
  const Eigen::Vector2d expected = *Project(camera, T_world_cam.rotation.inverse() * d);
  // The spot's centroid is its centre's image up to the distortion of a 3-pixel (0.037 rad, ~12 px) spot.
  EXPECT_LT((Eigen::Vector2d(sx / sum, sy / sum) - expected).norm(), 1.0);
}

// Real data: Poly Haven's studio_small_08 (CC0; 4 lamps). Its fisheye view keeps the lamps: every lamp blob
// of the panorama (5 % of the maximum) appears in the fisheye view where Project puts its direction.
TEST(ProbeRenderer, PolyHavenStudioPanoramaKeepsItsLamps) {
  LIGHTCAP_REQUIRE_DATA(path, "polyhaven_studio_hdr/studio_small_08_1k.hdr");
  std::string why;
  const cv::Mat pano = ReadRadianceHdr(path, &why);
  ASSERT_FALSE(pano.empty()) << why;
  cv::Mat pano_gray;
  cv::extractChannel(pano, pano_gray, 1);
  double max_value;
  cv::minMaxLoc(pano_gray, nullptr, &max_value);
  cv::Mat mask = pano_gray > 0.05 * max_value, labels, st, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, st, centroids);
  std::vector<Eigen::Vector3d> lamp_dirs;
  for (int i = 1; i < n; ++i) {
    if (st.at<int>(i, cv::CC_STAT_AREA) < 500) continue;  // the lamps cover 1400–4300 px, the rest < 100
    lamp_dirs.push_back(DirectionOfPanoramaPixel(centroids.at<double>(i, 0), centroids.at<double>(i, 1), pano.cols, pano.rows));
  }
  ASSERT_EQ(lamp_dirs.size(), 4u) << "SOURCE.txt: 4 large blobs at 5 % of the maximum";
  // Probe looking straight up (camera z = world +Z): the lamps at 12–19° elevation are at θ ≈ 71–78°.
  const Rigid3d T_world_cam = Rigid3d::Identity();
  const CameraIntrinsics camera = SmallProbe();
  const cv::Mat view = RenderProbeFromPanorama(camera, T_world_cam, pano);
  cv::Mat view_gray;
  cv::extractChannel(view, view_gray, 1);
  for (const Eigen::Vector3d& d : lamp_dirs) {
    const auto uv = Project(camera, d);
    ASSERT_TRUE(uv);
    const int x = static_cast<int>(std::round(uv->x())), y = static_cast<int>(std::round(uv->y()));
    EXPECT_GT(view_gray.at<float>(y, x), 0.05 * max_value) << "lamp towards (" << d.transpose() << ")";
  }
}

TEST(ProbeRenderer, NoiseIsDeterministic) {
  const CameraIntrinsics camera = SmallProbe();
  LampEmitter lamp;
  lamp.center_world = LampCentre(30);
  lamp.brightness = 10;
  ProbeEnvironment env;
  env.zenith_rgb = env.horizon_rgb = env.floor_rgb = Eigen::Vector3d::Constant(1e-4);
  const SensorNoise noise{1e-5, 1e-6};
  const cv::Mat a = RenderProbeHdr(camera, Rigid3d::Identity(), {lamp}, env, noise, 5);
  const cv::Mat b = RenderProbeHdr(camera, Rigid3d::Identity(), {lamp}, env, noise, 5);
  const cv::Mat c = RenderProbeHdr(camera, Rigid3d::Identity(), {lamp}, env, noise, 6);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

// The renderer's inverse (limits computed once) is common's KannalaBrandt::Unproject: same validity, bearings
// equal to 1e-12, over the whole image and beyond the model's domain.
TEST(KannalaBrandtInverse, AgreesWithCommonUnproject) {
  for (const CameraIntrinsics& camera : {SmallProbe(), testing::FullProbe()}) {
    const KannalaBrandtInverse inverse(camera.params.data());
    int valid = 0, invalid = 0;
    for (double v = -0.5; v < camera.height; v += camera.height / 97.3) {
      for (double u = -0.5; u < camera.width; u += camera.width / 101.7) {
        Eigen::Vector3d a, b;
        const bool ok_a = inverse.Bearing(u, v, &a);
        const bool ok_b = Unproject(camera, Eigen::Vector2d(u, v), &b).ok();
        ASSERT_EQ(ok_a, ok_b) << u << "," << v;
        if (ok_a) {
          ++valid;
          ASSERT_LT((a - b).norm(), 1e-12) << u << "," << v;
        } else {
          ++invalid;
        }
      }
    }
    EXPECT_GT(valid, 1000);
    EXPECT_GT(invalid, 10);  // the corners of the small probe lie beyond the model's fold
  }
}

TEST(ProbeRenderer, RejectsAPinholeCamera) {
  EXPECT_THROW(RenderProbeHdr(testing::MildWitness(), Rigid3d::Identity(), {}, ProbeEnvironment{}, SensorNoise{}, 0),
               std::invalid_argument);
}

}  // namespace
}  // namespace lightcap::sim
