// Tests of LDR bracket exposure: hard clipping, inverse response within quantisation, deterministic noise.
#include "sim/render/bracket.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>

namespace lightcap::sim {
namespace {

// A log ramp of radiance from 1e-4 to 1e2 over 3 × 4096 channel values.
cv::Mat RadianceRamp() {
  cv::Mat r(1, 4096, CV_32FC3);
  for (int i = 0; i < 4096; ++i) {
    for (int c = 0; c < 3; ++c) r.at<cv::Vec3f>(0, i)[c] = static_cast<float>(std::pow(10.0, -4 + 6.0 * (3 * i + c) / (3 * 4096.0)));
  }
  return r;
}

CameraResponse Response(ResponseCurve curve, int bits, double gain) {
  CameraResponse r;
  r.curve = curve;
  r.bits = bits;
  r.gain = gain;
  return r;
}

// DN = MaxDn() wherever gain·L·t ≥ 1 (clipped); elsewhere the exposure lies in the DN's quantisation interval,
// so the inverse response recovers the radiance within that interval's width.
TEST(Bracket, ClipsAtSaturationAndInvertsWithinQuantisation) {
  const cv::Mat radiance = RadianceRamp();
  for (const CameraResponse& r : {Response(ResponseCurve::kSrgb, 8, 1.0), Response(ResponseCurve::kGamma, 8, 2.0),
                                  Response(ResponseCurve::kLinear, 16, 0.5), Response(ResponseCurve::kSrgb, 12, 1.0)}) {
    for (const double t : {1.0 / 8000, 1.0 / 250, 1.0 / 8, 1.0}) {
      const cv::Mat dn = ExposeBracket(radiance, t, r);
      ASSERT_EQ(dn.type(), r.bits == 8 ? CV_8UC3 : CV_16UC3);
      int clipped = 0, unclipped = 0;
      for (int i = 0; i < radiance.cols; ++i) {
        for (int c = 0; c < 3; ++c) {
          const double L = radiance.at<cv::Vec3f>(0, i)[c];
          const double x = r.gain * static_cast<float>(L) * t;
          const int d = r.bits == 8 ? dn.at<cv::Vec3b>(0, i)[c] : dn.at<cv::Vec3w>(0, i)[c];
          if (x >= 1.0) {
            ASSERT_EQ(d, r.MaxDn()) << "x " << x;
            ++clipped;
            continue;
          }
          double lo, hi;
          ExposureIntervalOfDn(r, d, &lo, &hi);
          ASSERT_GE(x, lo * (1 - 1e-12)) << "dn " << d;
          ASSERT_LT(x, hi * (1 + 1e-12)) << "dn " << d;
          if (d < r.MaxDn()) {
            ++unclipped;
            const double recovered = RadianceOfDn(r, d, t);
            ASSERT_LE(std::abs(recovered - L), (hi - lo) / (r.gain * t) * (1 + 1e-9) + 1e-12) << "dn " << d;
          }
        }
      }
      EXPECT_GT(clipped + unclipped, 0);
    }
  }
}

TEST(Bracket, NoiseIsDeterministicAndClippedPixelsStayAtMax) {
  const cv::Mat radiance = RadianceRamp();
  const CameraResponse r = Response(ResponseCurve::kSrgb, 8, 1.0);
  const SensorNoise noise{1.5, 0.2};  // linear DN
  const cv::Mat a = ExposeBracket(radiance, 0.1, r, noise, 9);
  const cv::Mat b = ExposeBracket(radiance, 0.1, r, noise, 9);
  const cv::Mat c = ExposeBracket(radiance, 0.1, r, noise, 10);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  for (int i = 0; i < radiance.cols; ++i) {
    for (int ch = 0; ch < 3; ++ch) {
      const double x = 0.1 * radiance.at<cv::Vec3f>(0, i)[ch];
      // 8σ above saturation (σ ≤ √(1.5² + 0.2·255·2)/255 ≈ 0.04): clipped with certainty.
      if (x > 1.3) {
        EXPECT_EQ(a.at<cv::Vec3b>(0, i)[ch], 255);
      }
    }
  }
}

TEST(Bracket, RejectsBadArguments) {
  const cv::Mat radiance = RadianceRamp();
  EXPECT_THROW(ExposeBracket(radiance, 0.0, CameraResponse{}), std::invalid_argument);
  CameraResponse bad;
  bad.bits = 20;
  EXPECT_THROW(ExposeBracket(radiance, 0.01, bad), std::invalid_argument);
  EXPECT_THROW(ExposeBracket(cv::Mat(2, 2, CV_8UC3), 0.01, CameraResponse{}), std::invalid_argument);
}

}  // namespace
}  // namespace lightcap::sim
