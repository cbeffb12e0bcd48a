// Tests of host/lights/blob_detector: rendered lamps (exact B and centroid), rejects, the simulated default studio
// at images level, real HDR panoramas seen through the probe's fisheye, and `lightcap blobs` as a process.
#include "host/lights/blob_detector.h"
#include "host/lights/synthetic_lights.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/camera/kannala_brandt.h"
#include "common/session/session_folder.h"
#include "common/session/truth.h"
#include "sim/observation.h"
#include "sim/render/hdr_io.h"
#include "sim/render/probe_renderer.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap::lights {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The default scenario's probe (6000 × 4000 Kannala–Brandt) scaled down by `factor`.
CameraIntrinsics ProbeCamera(int factor) { return DownscaledIntrinsics(SyntheticProbeCamera(), factor); }

// A camera at the origin looking up (optical axis = world +z), turned by `yaw` about z.
Rigid3d LookingUp(double yaw_rad = 0.0) {
  Rigid3d T;
  T.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  T.translation.setZero();
  return T;
}

// The world point at distance d along (azimuth, elevation) from the origin.
Eigen::Vector3d AtDirection(double azimuth_rad, double elevation_rad, double d) {
  return d * Eigen::Vector3d(std::cos(elevation_rad) * std::cos(azimuth_rad),
                             std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad));
}

// A dim studio background of level `b` (linear), with a slow azimuthal variation of ±20 %.
sim::ProbeEnvironment DimStudio(double b) {
  sim::ProbeEnvironment e;
  e.zenith_rgb = Eigen::Vector3d::Constant(b);
  e.horizon_rgb = Eigen::Vector3d::Constant(0.8 * b);
  e.floor_rgb = Eigen::Vector3d::Constant(0.4 * b);
  e.wall_variation = 0.2;
  return e;
}

BlobDetectorOptions Options() { return BlobDetectorOptions{}; }

cv::Mat Render(const CameraIntrinsics& cam, const std::vector<sim::LampEmitter>& lamps, double background,
               std::vector<sim::ProbeLampStats>* stats = nullptr) {
  sim::ProbeRenderOptions o;
  o.max_field_angle_rad = Options().max_field_angle_rad;
  return sim::RenderProbeHdr(cam, LookingUp(), lamps, DimStudio(background), {}, 7, o, stats);
}

// A lamp 5 stops (32×) above a dim background is found next to one 12 stops above it, with B within 0.1 % and
// the centroid within 0.01 px of the projected lamp centre. The renderer makes each blob sum to B exactly over its
// footprint (float rounding ~1e-7), its silhouette supersampled 8×8 (centroid ≲ 0.01 px); what is left is the
// background under the skirt (subtracted with the ring's median; the ±20 % background gradient leaves ~0.2·b per
// skirt pixel, ~1e-4 of B here).
TEST(BlobDetector, DimLampNextToABrightOneIsFoundWithExactBrightnessAndCentroid) {
  const CameraIntrinsics cam = ProbeCamera(4);
  const double b = 1e-4;
  const double r = 0.08;  // 8 cm at 3 m: ~7 px radius at this scale
  std::vector<sim::LampEmitter> lamps(2);
  lamps[0].center_world = AtDirection(30 * kDeg, 50 * kDeg, 3.0);
  lamps[1].center_world = AtDirection(200 * kDeg, 40 * kDeg, 3.0);
  for (sim::LampEmitter& l : lamps) l.radius_m = r;
  // brightness = pixel radiance × footprint area: render once to learn the areas.
  std::vector<sim::ProbeLampStats> stats;
  lamps[0].brightness = lamps[1].brightness = 1.0;
  Render(cam, lamps, b, &stats);
  lamps[0].brightness = 32 * b * stats[0].coverage_px;
  lamps[1].brightness = 4096 * b * stats[1].coverage_px;
  const cv::Mat hdr = Render(cam, lamps, b, &stats);
  const BlobDetection d = DetectBlobs(hdr, cam, Options(), {}, "two-lamps");
  ASSERT_EQ(d.blobs.size(), 2u) << "threshold " << d.threshold << " background " << d.background;
  EXPECT_NEAR(d.background, b, 0.3 * b);
  for (std::size_t k = 0; k < stats.size(); ++k) {
    const sim::ProbeLampStats& s = stats[k];
    const auto it = std::min_element(d.blobs.begin(), d.blobs.end(), [&](const auto& x, const auto& y) {
      return (x.centroid_px - s.centroid_px).norm() < (y.centroid_px - s.centroid_px).norm();
    });
    const double brightness = s.pixel_radiance * s.coverage_px;
    // The camera is at the origin with the world's axes: the lamp's centre projects to its world position.
    const Eigen::Vector2d centre = *Project(cam, lamps[k].center_world);
    EXPECT_LT((it->centroid_px - centre).norm(), 0.01) << s.centroid_px.transpose();
    EXPECT_NEAR(it->brightness_sum, brightness, 1e-3 * brightness) << s.centroid_px.transpose();
    EXPECT_FALSE(it->saturated);
  }
}

// A lamp only 4 stops (16×) above the background is not a light source (a window, a lit wall): rejected as dim.
TEST(BlobDetector, SourceBelowFiveStopsIsRejectedAsDim) {
  const CameraIntrinsics cam = ProbeCamera(4);
  const double b = 1e-4;
  sim::LampEmitter lamp;
  lamp.center_world = AtDirection(30 * kDeg, 50 * kDeg, 3.0);
  lamp.radius_m = 0.1;
  std::vector<sim::ProbeLampStats> stats;
  lamp.brightness = 1.0;
  Render(cam, {lamp}, b, &stats);
  lamp.brightness = 16 * b * stats[0].coverage_px;
  const BlobDetection d = DetectBlobs(Render(cam, {lamp}, b), cam, Options(), {}, "dim");
  EXPECT_TRUE(d.blobs.empty());
  EXPECT_EQ(d.rejected_dim, 1);
}

// A background with its ±20 % variation and its darker floor, at any level, makes no blob; nor does a black image.
TEST(BlobDetector, DimBackgroundMakesNoBlob) {
  const CameraIntrinsics cam = ProbeCamera(4);
  for (const double b : {1e-6, 1e-3, 1.0}) {
    const BlobDetection d = DetectBlobs(Render(cam, {}, b), cam, Options(), {}, "background");
    EXPECT_TRUE(d.blobs.empty()) << b;
    EXPECT_EQ(d.num_components, 0) << b;
  }
  const cv::Mat black(cam.height, cam.width, CV_32FC3, cv::Scalar::all(0));
  EXPECT_TRUE(DetectBlobs(black, cam, Options(), {}, "black").blobs.empty());
}

// A hot pixel (one pixel 1000× the background) is no blob and is counted: removed before the components.
TEST(BlobDetector, HotPixelsAreRemoved) {
  const CameraIntrinsics cam = ProbeCamera(4);
  const double b = 1e-4;
  cv::Mat hdr = Render(cam, {}, b);
  hdr.at<cv::Vec3f>(300, 700) = cv::Vec3f::all(static_cast<float>(1000 * b));
  const BlobDetection d = DetectBlobs(hdr, cam, Options(), {}, "hot");
  EXPECT_TRUE(d.blobs.empty());
  EXPECT_EQ(d.hot_pixels, 1);
  EXPECT_EQ(d.rejected_small, 0);  // removed before the components, not as a tiny blob
}

// A lamp cut by the image circle (θ at the 95° edge) is rejected, one just inside is kept; a 2 × 2 spot is tiny.
TEST(BlobDetector, BorderAndTinyBlobsAreRejected) {
  const CameraIntrinsics cam = ProbeCamera(4);
  const double b = 1e-4;
  sim::LampEmitter cut, inside;
  cut.center_world = AtDirection(10 * kDeg, -5 * kDeg, 3.0);     // θ = 95°: half outside the circle
  inside.center_world = AtDirection(100 * kDeg, 5 * kDeg, 3.0);  // θ = 85°: ~35 px inside at this scale
  cut.radius_m = inside.radius_m = 0.1;
  cut.brightness = inside.brightness = 10.0;  // ~0.03 per pixel: 300× the background
  cv::Mat hdr = Render(cam, {cut, inside}, b);
  for (int v = 0; v < 2; ++v)
    for (int u = 0; u < 2; ++u) hdr.at<cv::Vec3f>(500 + v, 600 + u) = cv::Vec3f::all(static_cast<float>(1000 * b));
  const BlobDetection d = DetectBlobs(hdr, cam, Options(), {}, "rejects");
  ASSERT_EQ(d.blobs.size(), 1u);
  const Eigen::Vector2d expected = *Project(cam, inside.center_world);
  EXPECT_LT((d.blobs[0].centroid_px - expected).norm(), 0.5);
  EXPECT_EQ(d.rejected_border, 1);
  EXPECT_EQ(d.rejected_small, 1);
}

// NaN or Inf anywhere is an input error naming the image and the first such pixel (docs/lights.md); so are a
// wrong type, size or option.
TEST(BlobDetector, InvalidInputIsAnErrorNamingIt) {
  const CameraIntrinsics cam = ProbeCamera(10);
  cv::Mat hdr(cam.height, cam.width, CV_32FC3, cv::Scalar::all(1e-4));
  hdr.at<cv::Vec3f>(7, 11)[1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(lightcap::testing::ErrorOf([&] { DetectBlobs(hdr, cam, Options(), {}, "p.hdr"); }),
            "p.hdr: pixel (11, 7) is NaN: not a valid linear HDR image");
  hdr.at<cv::Vec3f>(7, 11)[1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(lightcap::testing::ErrorOf([&] { DetectBlobs(hdr, cam, Options(), {}, "p.hdr"); }),
            "p.hdr: pixel (11, 7) is infinite: not a valid linear HDR image");
  const cv::Mat small(10, 10, CV_32FC3, cv::Scalar::all(0));
  EXPECT_EQ(lightcap::testing::ErrorOf([&] { DetectBlobs(small, cam, Options(), {}, "p.hdr"); }),
            "p.hdr: image is 10x10, the probe camera is 600x400");
  BlobDetectorOptions bad;
  bad.threshold_rel = 0;
  EXPECT_EQ(lightcap::testing::ErrorOf([&] { DetectBlobs(hdr, cam, bad, {}, "p.hdr"); }),
            "p.hdr: blob detector options: threshold_rel must be in (0, 1)");
}

// saturated: a channel at the saturation level, or the mask of the shortest exposure.
TEST(BlobDetector, SaturatedFlagFromLevelOrMask) {
  const CameraIntrinsics cam = ProbeCamera(4);
  sim::LampEmitter lamp;
  lamp.center_world = AtDirection(0, 60 * kDeg, 3.0);
  lamp.radius_m = 0.1;
  lamp.brightness = 10.0;
  std::vector<sim::ProbeLampStats> stats;
  const cv::Mat hdr = Render(cam, {lamp}, 1e-4, &stats);
  BlobDetectorOptions o = Options();
  ASSERT_EQ(DetectBlobs(hdr, cam, o, {}, "s").blobs.size(), 1u);
  EXPECT_FALSE(DetectBlobs(hdr, cam, o, {}, "s").blobs[0].saturated);
  o.saturation_level = 0.999 * stats[0].pixel_radiance;
  EXPECT_TRUE(DetectBlobs(hdr, cam, o, {}, "s").blobs[0].saturated);
  o.saturation_level = 1.001 * stats[0].pixel_radiance;
  EXPECT_FALSE(DetectBlobs(hdr, cam, o, {}, "s").blobs[0].saturated);
  cv::Mat mask(hdr.size(), CV_8UC1, cv::Scalar(0));
  mask.at<uint8_t>(cvRound(stats[0].centroid_px.y()), cvRound(stats[0].centroid_px.x())) = 1;
  EXPECT_TRUE(DetectBlobs(hdr, cam, o, mask, "s").blobs[0].saturated);
}

// The default studio at images level, every noise off, `probes` probes, 4 calibration views (the probe images
// are what this is about) and the probe camera `factor` times smaller (a 24 MP probe image costs seconds to
// render, write and read).
sim::Scenario ImagesScenario(int probes, int factor) {
  sim::Scenario s = sim::LoadScenario(lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml");
  s.probing->path->count = probes;
  s.calibration.generate->count = 4;
  s.hand_eye.reset();
  s.noise = sim::NoiseSpec{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, {}};
  for (StudioCamera& c : s.studio.cameras)
    if (c.role == CameraRole::kProbe) c.intrinsics = ProbeCamera(factor);
  return s;
}

void WriteImagesSession(const sim::Scenario& s, const std::filesystem::path& dir) {
  sim::SimulationOptions options;
  options.replace_existing = true;
  options.level = session::SimulationLevel::kImages;
  sim::WriteSession(s, options, dir);
}

// The area centroid of a sphere's image (what the renderer's coverage-weighted footprint centroid is, up to its
// 8×8 edge supersampling): the projected outline of the cone of directions that hit the sphere, 720 vertices,
// shoelace formula. It differs from the projection of the centre by the fisheye's perspective/distortion bias.
Eigen::Vector2d SphereImageCentroid(const CameraIntrinsics& cam, const Rigid3d& T_world_cam,
                                    const Eigen::Vector3d& centre_world, double radius_m) {
  const Eigen::Vector3d c = T_world_cam.Inverse() * centre_world;
  const Eigen::Vector3d u = c.normalized();
  const Eigen::Vector3d e1 = u.unitOrthogonal();
  const Eigen::Vector3d e2 = u.cross(e1);
  const double rho = std::asin(radius_m / c.norm());
  std::vector<Eigen::Vector2d> poly;
  for (int k = 0; k < 720; ++k) {
    const double t = 2 * std::numbers::pi * k / 720;
    poly.push_back(*Project(cam, std::cos(rho) * u + std::sin(rho) * (std::cos(t) * e1 + std::sin(t) * e2)));
  }
  double area = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Eigen::Vector2d& a = poly[k];
    const Eigen::Vector2d& b = poly[(k + 1) % poly.size()];
    const double cross = a.x() * b.y() - b.x() * a.y();
    area += cross;
    sum += cross * (a + b);
  }
  return sum / (3 * area);
}

cv::Mat ReadHdr(const std::filesystem::path& path) {
  return cv::imread(path.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
}

// Every lamp the truth says a probe sees has exactly one blob, and there is no other; B is within 1 % of the
// features level's B (sim::ObserveLamp: the value blobs.yaml holds at features level with noise off) and the
// centroid (the ray centroid) within 0.02 px of the projected lamp centre (the features level's centroid), where
// the sphere's pixel-space image centroid (SphereImageCentroid) is up to 0.06 px off it at this resolution. The
// bounds: the renderer makes each blob sum to B over its
// footprint exactly, so what remains is the .hdr file's RGBE rounding (dithered, unbiased, ≤ 0.39 % per pixel:
// ~0.01 % on a sum of hundreds of pixels), the background left under the skirt (b/k ≈ 1/500 of the pixel value,
// corrected by the ring's median and the occlusion term), and for the centroid the edge pixels' coverage
// quantised to 1/64 by the renderer's 8×8 supersampling (random-like along an outline of ~100 px: ≲ 0.01 px) and
// the planar approximation of each pixel's solid angle (relative error ~(pixel angle)² ≈ 1e-6).
// Lamps whose disc comes within the detector's reach of the image circle are rejected (border), not compared.
TEST(BlobDetectorSimulated, DefaultStudioImagesLevelMatchesTheTruth) {
  const sim::Scenario scenario = ImagesScenario(6, 2);
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  WriteImagesSession(scenario, dir);
  const session::SessionPaths paths(dir);
  const session::Truth truth = session::ReadTruth(paths.TruthYaml());
  const CameraIntrinsics& cam = truth.FindCamera("probe")->intrinsics;
  BlobDetectorOptions options = Options();
  options.max_field_angle_rad = scenario.probe_max_field_angle_rad;
  BlobDetectorOptions no_growth = options;
  no_growth.grow_px = 0;
  const double* p = cam.params.data();
  const double circle_px = p[0] * KannalaBrandt::ThetaD(p, options.max_field_angle_rad);
  const double reach = options.grow_px + options.background_ring_px + options.border_margin_px + 2;
  double worst_centroid = 0, worst_bias = 0, worst_footprint = 0, worst_b = 0, worst_b_no_growth = 0;
  int compared = 0, near_border = 0;
  for (const session::TruthProbe& probe : truth.probes) {
    const cv::Mat hdr = ReadHdr(paths.Resolve(session::SessionPaths::RelativeProbeHdr(probe.index)));
    ASSERT_EQ(hdr.type(), CV_32FC3);
    const BlobDetection d = DetectBlobs(hdr, cam, options, {}, "probe " + std::to_string(probe.index));
    const BlobDetection d0 = DetectBlobs(hdr, cam, no_growth, {}, "probe " + std::to_string(probe.index));
    std::vector<int> taken(d.blobs.size(), 0);
    for (const std::string& id : probe.lamps_seen) {
      const session::TruthLamp& lamp =
          *std::find_if(truth.lamps.begin(), truth.lamps.end(), [&](const auto& l) { return l.id == id; });
      const std::optional<sim::LampObservation> obs =
          sim::ObserveLamp(cam, probe.T_world_probe, lamp, truth.radiometric_alpha, std::numbers::pi);
      if (!obs) {  // the centre projects outside the image: a cut blob
        ++near_border;
        continue;
      }
      const double radius = std::sqrt(obs->area_px / std::numbers::pi);
      const double from_centre = (obs->centre_px - Eigen::Vector2d(p[2], p[3])).norm();
      std::vector<std::size_t> near;
      for (std::size_t j = 0; j < d.blobs.size(); ++j)
        if ((d.blobs[j].centroid_px - obs->centre_px).norm() < radius + 1) near.push_back(j);
      // Well inside: exactly one blob. Within the detector's reach of the image circle (grown region and ring,
      // up to √2 farther along a diagonal): rejected or kept, at most one.
      if (from_centre + radius + std::numbers::sqrt2 * reach > circle_px) {
        ++near_border;
        ASSERT_LE(near.size(), 1u) << id << " probe " << probe.index;
        if (near.empty()) continue;
      }
      ASSERT_EQ(near.size(), 1u) << id << " probe " << probe.index << " B " << obs->brightness;
      const session::ProbeBlob& blob = d.blobs[near[0]];
      ++taken[near[0]];
      ++compared;
      const Eigen::Vector2d footprint = SphereImageCentroid(cam, probe.T_world_probe, lamp.position_m, lamp.radius_m);
      const double bias = (footprint - obs->centre_px).norm();
      worst_bias = std::max(worst_bias, bias);
      worst_footprint = std::max(worst_footprint, (blob.centroid_px - footprint).norm());
      worst_centroid = std::max(worst_centroid, (blob.centroid_px - obs->centre_px).norm());
      worst_b = std::max(worst_b, std::abs(blob.brightness_sum / obs->brightness - 1));
      for (const session::ProbeBlob& b0 : d0.blobs)
        if ((b0.centroid_px - obs->centre_px).norm() < radius + 1)
          worst_b_no_growth = std::max(worst_b_no_growth, std::abs(b0.brightness_sum / obs->brightness - 1));
      EXPECT_LT((blob.centroid_px - obs->centre_px).norm(), 0.02) << id << " probe " << probe.index;
      EXPECT_NEAR(blob.brightness_sum, obs->brightness, 0.01 * obs->brightness) << id << " probe " << probe.index;
      EXPECT_FALSE(blob.saturated);
    }
    for (std::size_t j = 0; j < d.blobs.size(); ++j)
      EXPECT_EQ(taken[j], 1) << "probe " << probe.index << " blob at " << d.blobs[j].centroid_px.transpose();
  }
  std::printf(
      "compared %d lamp blobs (%d near the image circle): centroid vs projected centre worst %.4f px "
      "(image-centroid bias of the sphere up to %.4f px), vs the sphere's image centroid worst %.4f px; worst "
      "B %.4f %% (component only, no growth: %.3f %%)\n",
      compared, near_border, worst_centroid, worst_bias, worst_footprint, 100 * worst_b, 100 * worst_b_no_growth);
  EXPECT_GE(compared, 12);
  std::filesystem::remove_all(dir);
}

// The fisheye view (probe looking up, 4× smaller than the default probe) of a real studio panorama.
cv::Mat PanoramaView(const std::filesystem::path& file, const CameraIntrinsics& cam) {
  std::string why;
  const cv::Mat pano = sim::ReadRadianceHdr(file, &why);
  EXPECT_FALSE(pano.empty()) << why;
  sim::ProbeRenderOptions o;
  o.max_field_angle_rad = Options().max_field_angle_rad;
  return sim::RenderProbeFromPanorama(cam, LookingUp(), pano, 1.0, {}, 0, o);
}

// studio_small_08 (4 lamps: 2 octaboxes, 2 strip softboxes, at elevations 12–19°, θ 71–78° in this view): exactly
// 4 blobs, each at one of the lamps of SOURCE.txt. Its directions are "about" (the centroid of a 5 %-of-maximum
// region in the panorama, rounded to 0.1°); the softboxes span several degrees, and a centroid of the part above
// another threshold moves within the source, so the bound is 3° (a source's angular half-size is ≥ 3°, and the
// next lamp is ≥ 60° away).
TEST(BlobDetectorRealContent, StudioWithFourLampsGivesFourBlobsAtTheLamps) {
  LIGHTCAP_REQUIRE_DATA(file, "polyhaven_studio_hdr/studio_small_08_1k.hdr");
  const CameraIntrinsics cam = ProbeCamera(4);
  const BlobDetection d = DetectBlobs(PanoramaView(file, cam), cam, Options(), {}, file.string());
  std::printf("background %.4g, robust max %.4g, threshold %.4g, %d components, %zu blobs\n", d.background,
              d.robust_max, d.threshold, d.num_components, d.blobs.size());
  // SOURCE.txt: (azimuth to the right of the centre column, elevation), degrees; here azimuth a = −that.
  const std::array<std::array<double, 2>, 4> lamps = {{{54.8, 18.1}, {132.6, 18.5}, {-172.5, 12.5}, {-11.8, 15.6}}};
  std::array<int, 4> found{};
  for (std::size_t j = 0; j < d.blobs.size(); ++j) {
    const session::ProbeBlob& blob = d.blobs[j];
    std::printf("  peak %.4g (%.1f x background), ring %.4g, %d px summed\n", d.details[j].peak,
                d.details[j].peak / d.background, d.details[j].local_background, d.details[j].grown_px);
    Eigen::Vector3d bearing;
    ASSERT_TRUE(Unproject(cam, blob.centroid_px, &bearing).ok());
    const Eigen::Vector3d dir = LookingUp().rotation * bearing;
    double best = 180;
    int best_k = -1;
    for (int k = 0; k < 4; ++k) {
      const double angle = sim::AngleBetween(dir, AtDirection(-lamps[k][0] * kDeg, lamps[k][1] * kDeg, 1.0)) / kDeg;
      if (angle < best) best = angle, best_k = k;
    }
    std::printf("blob at (%.1f, %.1f) px, B %.4g, area %.0f px: %.2f deg from lamp %d\n", blob.centroid_px.x(),
                blob.centroid_px.y(), blob.brightness_sum, blob.area_px, best, best_k);
    EXPECT_LT(best, 3.0) << blob.centroid_px.transpose();
    ++found[static_cast<std::size_t>(best_k)];
  }
  EXPECT_EQ(d.blobs.size(), 4u);
  EXPECT_EQ(found, (std::array<int, 4>{1, 1, 1, 1}));
}

// brown_photostudio_06: lit by windows only (extended sources), no spot light: no blob.
TEST(BlobDetectorRealContent, WindowLitStudioGivesNoBlob) {
  LIGHTCAP_REQUIRE_DATA(file, "polyhaven_studio_hdr/brown_photostudio_06_1k.hdr");
  const CameraIntrinsics cam = ProbeCamera(4);
  const BlobDetection d = DetectBlobs(PanoramaView(file, cam), cam, Options(), {}, file.string());
  std::printf("background %.4g, robust max %.4g, threshold %.4g, %d components, %zu blobs\n", d.background,
              d.robust_max, d.threshold, d.num_components, d.blobs.size());
  for (std::size_t j = 0; j < d.blobs.size(); ++j)
    std::printf("blob at (%.1f, %.1f) px, B %.4g, area %.0f px, peak %.4g (%.1f x background), ring %.4g\n",
                d.blobs[j].centroid_px.x(), d.blobs[j].centroid_px.y(), d.blobs[j].brightness_sum, d.blobs[j].area_px,
                d.details[j].peak, d.details[j].peak / d.background, d.details[j].local_background);
  EXPECT_TRUE(d.blobs.empty());
}

using RunResult = lightcap::testing::CommandResult;

// `lightcap ARGS`, stdout and stderr captured apart.
RunResult RunCli(const std::string& args) { return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args); }

// lightcap blobs on an images-level session writes out/blobs.yaml (one entry per capture), which lightcap
// estimate --truth-poses reads (lights.json names it) and triangulates every lamp seen by ≥ 2 probes; a capture
// without an hdr_file is one line naming it, exit 2.
TEST(BlobsCli, DetectsAndEstimateReadsTheBlobs) {
  const sim::Scenario scenario = ImagesScenario(6, 4);
  const std::filesystem::path dir = lightcap::testing::ScratchDir() / "session";
  WriteImagesSession(scenario, dir);
  const session::SessionPaths paths(dir);
  RunResult r = RunCli("blobs " + dir.string() + " --field-of-view 190");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos) << r.out;
  const session::ProbeBlobs blobs = session::ReadProbeBlobs(paths.OutBlobsYaml());
  EXPECT_EQ(blobs.camera_id, "probe");
  ASSERT_EQ(blobs.probes.size(), 6u);
  r = RunCli("estimate " + dir.string() + " --truth-poses");
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;  // 6 probes: a fall-off may be degenerate
  std::ifstream json(paths.OutDir() / "lights.json");
  const std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"blobs\": \"out/blobs.yaml\""), std::string::npos) << text.substr(0, 400);
  std::printf("%s", r.out.c_str());
  // Every lamp of the truth (each seen by ≥ 2 of the 6 probes) becomes a light, every detected blob is matched.
  const session::Truth truth = session::ReadTruth(paths.TruthYaml());
  int seen = 0;
  for (const session::TruthProbe& probe : truth.probes) seen += static_cast<int>(probe.lamps_seen.size());
  EXPECT_NE(r.out.find(std::to_string(truth.lamps.size()) + " lights"), std::string::npos) << r.out;
  EXPECT_NE(
      r.out.find(" 0 single-probe blobs, " + std::to_string(seen) + " of " + std::to_string(seen) + " blobs matched"),
      std::string::npos)
      << r.out;

  session::ProbeCaptures captures = session::ReadProbeCaptures(paths.CapturesYaml());
  captures.captures[2].hdr_file.clear();
  session::WriteProbeCaptures(captures, paths.CapturesYaml());
  r = RunCli("blobs " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: " + paths.CapturesYaml().string() +
                       ": captures[2]: probe 2 has neither a linear HDR image nor LDR brackets\n");
  std::filesystem::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace lightcap::lights
