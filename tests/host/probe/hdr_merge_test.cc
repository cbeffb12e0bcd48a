// Tests of host/probe/hdr_merge: brackets exposed by the simulator's camera response (sim/render/bracket.h) from
// a rendered probe image are merged back and compared with the rendered radiance, pixel by pixel and as lamp blobs.
#include "host/probe/hdr_merge.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <numbers>

#include "common/camera/camera_model.h"
#include "common/camera/kannala_brandt.h"
#include "host/lights/blob_detector.h"
#include "sim/render/bracket.h"
#include "host/lights/synthetic_lights.h"
#include "sim/render/probe_renderer.h"
#include "tests/host/probe/two_lamp_probe.h"

namespace lightcap::probe {
namespace {

// The default probe lens at a quarter of its resolution (1500 × 1000), looking straight up.
CameraIntrinsics Probe() { return test_scene::Probe(4); }

// Two lamps (pixel radiance 40 and 2) over a dim studio (1e-3): 15 stops from the background to the bright lamp.
struct Scene {
  cv::Mat radiance;
  std::vector<sim::ProbeLampStats> stats;
  std::vector<double> pixel_radiance{test_scene::kLampPixelRadiance[0], test_scene::kLampPixelRadiance[1]};
  Scene() {
    sim::ProbeEnvironment env;
    env.zenith_rgb = Eigen::Vector3d::Constant(1e-3);
    env.horizon_rgb = Eigen::Vector3d::Constant(0.8e-3);
    env.floor_rgb = Eigen::Vector3d::Constant(0.5e-3);
    radiance = test_scene::TwoLampRadiance(Probe(), env, &stats);
  }
};

const Scene& TheScene() {
  static const Scene s;
  return s;
}

// The simulator's response as the table a calibrated camera would have.
ResponseTable TableOf(const sim::CameraResponse& r) {
  ResponseTable t;
  t.max_dn = r.MaxDn();
  t.gain = r.gain;
  t.exposure_of_dn.resize(t.max_dn + 1);
  for (int z = 0; z < t.max_dn; ++z) t.exposure_of_dn[z] = sim::ExposureOfDn(r, z);
  double lo = 0, hi = 0;
  sim::ExposureIntervalOfDn(r, t.max_dn, &lo, &hi);
  t.exposure_of_dn[t.max_dn] = lo;  // the clip's lower bound
  return t;
}

std::vector<Exposure> Brackets(const cv::Mat& radiance, const sim::CameraResponse& r, double t0, double ratio, int n,
                               const sim::SensorNoise& noise = {}) {
  std::vector<Exposure> e;
  for (int k = 0; k < n; ++k) {
    const double t = t0 * std::pow(ratio, k);
    e.push_back({sim::ExposeBracket(radiance, t, r, noise, 10 + k), t});
  }
  return e;
}

// 8-bit sRGB brackets 2 stops apart (1/100 s … 655 s: the lamps' 40 down to the floor's 5e-4 each at x ≥ 1/4 in one
// of them): every pixel channel within 1 % of the rendered radiance. The bound: the best exposure of a value
// puts it at x ∈ [1/4, 1], where one sRGB DN step is ≤ 1.6 % of x (dx/x = 2.4/(1.055·255·x^(1/2.4))), so rounding
// to the nearest DN errs by ≤ 0.8 %, and the other exposures' weights only average such errors.
TEST(HdrMerge, EightBitSrgbBracketsReproduceTheRadianceWithinOnePercent) {
  const Scene& s = TheScene();
  sim::CameraResponse srgb;  // sRGB, 8 bit, gain 1
  const HdrMerge m = MergeBrackets(Brackets(s.radiance, srgb, 0.01, 4.0, 9), TableOf(srgb));
  double worst = 0, sum2 = 0;
  long n = 0;
  for (int y = 0; y < s.radiance.rows; ++y) {
    const float* truth = s.radiance.ptr<float>(y);
    const float* merged = m.radiance.ptr<float>(y);
    for (int i = 0; i < 3 * s.radiance.cols; ++i) {
      if (!(truth[i] > 0)) continue;  // outside the image circle
      const double e = std::abs(merged[i] / truth[i] - 1);
      worst = std::max(worst, e);
      sum2 += e * e;
      ++n;
    }
  }
  std::printf("%ld pixel channels: worst %.3f %%, RMS %.3f %%; clipped everywhere %d\n", n, 100 * worst,
              100 * std::sqrt(sum2 / n), m.clipped_everywhere);
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(m.clipped_everywhere, 0);
  EXPECT_EQ(cv::countNonZero(m.saturated), 0);
}

// The lamp blobs of the merged image: B within 1 % of the rendered B, not saturated — with the brackets' sensor
// noise too (read σ 0.5 DN, shot gain 0.2 DN per DN in linear DN: at the lamps' exposures, x ≈ 0.4–1, the noise is
// ~0.1–0.3 % per pixel and averages down over ~300 pixels).
TEST(HdrMerge, LampBlobSumsWithinOnePercent) {
  const Scene& s = TheScene();
  sim::CameraResponse srgb;
  for (const sim::SensorNoise noise : {sim::SensorNoise{}, sim::SensorNoise{0.5, 0.2}}) {
    const HdrMerge m = MergeBrackets(Brackets(s.radiance, srgb, 0.01, 4.0, 8, noise), TableOf(srgb));
    const lights::BlobDetection d = lights::DetectBlobs(m.radiance, Probe(), {}, m.saturated, "merged");
    ASSERT_EQ(d.blobs.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
      const double truth = s.pixel_radiance[k] * s.stats[k].coverage_px;
      const auto near = std::min_element(d.blobs.begin(), d.blobs.end(), [&](const auto& a, const auto& b) {
        return (a.centroid_px - s.stats[k].centroid_px).norm() < (b.centroid_px - s.stats[k].centroid_px).norm();
      });
      std::printf("lamp %zu (noise read %.1f): B %.5g vs %.5g (%+.3f %%)\n", k, noise.read_sigma,
                  near->brightness_sum, truth, 100 * (near->brightness_sum / truth - 1));
      EXPECT_NEAR(near->brightness_sum, truth, 0.01 * truth);
      EXPECT_FALSE(near->saturated);
    }
  }
}

// Brackets that start too long for the bright lamp (0.1 s: x = 4 at its core): that lamp clips in every exposure,
// its pixels carry the clip's lower bound and the mask, and its blob is flagged saturated (B is then a lower
// bound); the dim lamp is not.
TEST(HdrMerge, LampClippedInEveryExposureIsFlagged) {
  const Scene& s = TheScene();
  sim::CameraResponse srgb;
  const HdrMerge m = MergeBrackets(Brackets(s.radiance, srgb, 0.1, 4.0, 6), TableOf(srgb));
  EXPECT_GT(m.clipped_everywhere, 100);
  const lights::BlobDetection d = lights::DetectBlobs(m.radiance, Probe(), {}, m.saturated, "clipped");
  ASSERT_EQ(d.blobs.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto near = std::min_element(d.blobs.begin(), d.blobs.end(), [&](const auto& a, const auto& b) {
      return (a.centroid_px - s.stats[k].centroid_px).norm() < (b.centroid_px - s.stats[k].centroid_px).norm();
    });
    EXPECT_EQ(near->saturated, k == 0) << k;
    if (k == 0) {
      EXPECT_LT(near->brightness_sum, s.pixel_radiance[0] * s.stats[0].coverage_px);
    }
  }
}

// 12-bit linear brackets (a RAW-like sensor read): within 0.1 %.
TEST(HdrMerge, LinearTwelveBitBrackets) {
  const Scene& s = TheScene();
  sim::CameraResponse raw;
  raw.curve = sim::ResponseCurve::kLinear;
  raw.bits = 12;
  const HdrMerge m = MergeBrackets(Brackets(s.radiance, raw, 0.01, 8.0, 6), LinearResponse(12));
  double worst = 0;
  for (int y = 0; y < s.radiance.rows; ++y)
    for (int i = 0; i < 3 * s.radiance.cols; ++i) {
      const float t = s.radiance.ptr<float>(y)[i];
      if (t > 0) worst = std::max(worst, std::abs(m.radiance.ptr<float>(y)[i] / t - 1.0));
    }
  std::printf("12-bit linear: worst %.4f %%\n", 100 * worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(HdrMerge, BadInputIsRefused) {
  const cv::Mat a(4, 4, CV_8UC3, cv::Scalar::all(10)), b(4, 6, CV_8UC3, cv::Scalar::all(10));
  const ResponseTable r = LinearResponse(8);
  EXPECT_THROW(MergeBrackets({}, r), std::invalid_argument);
  EXPECT_THROW(MergeBrackets({{a, 0.01}, {b, 0.04}}, r), std::invalid_argument);
  EXPECT_THROW(MergeBrackets({{a, 0.0}}, r), std::invalid_argument);
  EXPECT_THROW(MergeBrackets({{cv::Mat(4, 4, CV_32FC3), 0.01}}, r), std::invalid_argument);
  ResponseTable bad = r;
  bad.exposure_of_dn[10] = 2.0;
  EXPECT_THROW(MergeBrackets({{a, 0.01}}, bad), std::invalid_argument);
  EXPECT_THROW(MergeBrackets({{a, 0.01}}, LinearResponse(12)), std::invalid_argument);  // 8-bit data, 12-bit table
}

}  // namespace
}  // namespace lightcap::probe
