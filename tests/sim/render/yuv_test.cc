// Tests of the BGR ↔ NV12 / I420 conversion: known values, OpenCV's BT.601 reference, round-trip bound.
#include "sim/render/yuv.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "tests/testing/test_support.h"

namespace lightcap::sim {
namespace {

cv::Mat Uniform(int w, int h, cv::Vec3b bgr) { return cv::Mat(h, w, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])); }

TEST(Yuv, KnownValues) {
  const auto white = BgrToNv12(Uniform(4, 2, {255, 255, 255}));
  EXPECT_EQ(white[0], 235);
  EXPECT_EQ(white[8], 128);
  EXPECT_EQ(white[9], 128);
  const auto black = BgrToNv12(Uniform(4, 2, {0, 0, 0}));
  EXPECT_EQ(black[0], 16);
  const auto full_white = BgrToI420(Uniform(4, 2, {255, 255, 255}), YuvMatrix::kBt601Full);
  EXPECT_EQ(full_white[0], 255);
  // Pure red, BT.601 limited: Y = 16 + 219·0.299 = 81.48, Cr = 128 + 224·0.5 = 240, Cb = 128 − 224·0.299/1.772 = 90.2.
  const auto red = BgrToNv12(Uniform(2, 2, {0, 0, 255}));
  EXPECT_EQ(red[0], 81);
  EXPECT_EQ(red[4], 90);
  EXPECT_EQ(red[5], 240);
  // BT.709 limited: Y = 16 + 219·0.2126 = 62.56.
  EXPECT_EQ(BgrToNv12(Uniform(2, 2, {0, 0, 255}), YuvMatrix::kBt709Limited)[0], 63);
}

// OpenCV's COLOR_BGR2YUV_I420 is BT.601 limited range too (fixed-point): our Y plane agrees within 1 DN, and
// chroma within 1 DN on block-constant colour.
TEST(Yuv, AgreesWithOpenCvBt601) {
  cv::RNG rng(lightcap::testing::TestSeed());
  cv::Mat small(60, 80, CV_8UC3);
  rng.fill(small, cv::RNG::UNIFORM, 0, 256);
  cv::Mat image;
  cv::resize(small, image, cv::Size(160, 120), 0, 0, cv::INTER_NEAREST);  // 2×2-constant blocks
  cv::Mat cv_i420;
  cv::cvtColor(image, cv_i420, cv::COLOR_BGR2YUV_I420);
  const auto ours = BgrToI420(image);
  ASSERT_EQ(ours.size(), cv_i420.total());
  int worst = 0;
  for (size_t i = 0; i < ours.size(); ++i) worst = std::max(worst, std::abs(ours[i] - cv_i420.data[i]));
  EXPECT_LE(worst, 1);
}

// BGR → YUV → BGR on block-constant colour stays within the quantisation bound, for every matrix; NV12 and I420
// hold the same samples.
TEST(Yuv, RoundTripWithinQuantisationBound) {
  std::mt19937_64 rng = lightcap::testing::TestRng();
  std::uniform_int_distribution<int> byte(0, 255);
  const int w = 320, h = 240;
  cv::Mat image(h, w, CV_8UC3);
  for (int y = 0; y < h; y += 2) {
    for (int x = 0; x < w; x += 2) {
      const cv::Vec3b c(byte(rng), byte(rng), byte(rng));
      image.at<cv::Vec3b>(y, x) = image.at<cv::Vec3b>(y, x + 1) = image.at<cv::Vec3b>(y + 1, x) =
          image.at<cv::Vec3b>(y + 1, x + 1) = c;
    }
  }
  for (const YuvMatrix m : {YuvMatrix::kBt601Limited, YuvMatrix::kBt709Limited, YuvMatrix::kBt601Full}) {
    const auto nv12 = BgrToNv12(image, m);
    const auto i420 = BgrToI420(image, m);
    ASSERT_EQ(nv12.size(), static_cast<size_t>(w * h * 3 / 2));
    EXPECT_EQ(std::memcmp(nv12.data(), i420.data(), w * h), 0);
    for (int k = 0; k < w * h / 4; ++k) {
      ASSERT_EQ(nv12[w * h + 2 * k], i420[w * h + k]);
      ASSERT_EQ(nv12[w * h + 2 * k + 1], i420[w * h + w * h / 4 + k]);
    }
    const cv::Mat back_nv12 = Nv12ToBgr(nv12, w, h, m);
    const cv::Mat back_i420 = I420ToBgr(i420, w, h, m);
    EXPECT_EQ(cv::norm(back_nv12, back_i420, cv::NORM_INF), 0.0);
    const YuvBound bound = YuvRoundTripBound(m);
    for (int c = 0; c < 3; ++c) {
      int worst = 0;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) worst = std::max(worst, std::abs(back_nv12.at<cv::Vec3b>(y, x)[c] - image.at<cv::Vec3b>(y, x)[c]));
      }
      std::printf("matrix %d channel %d: worst %d DN, bound %.2f DN\n", static_cast<int>(m), c, worst, bound.bgr[c]);
      EXPECT_LE(worst, static_cast<int>(std::floor(bound.bgr[c] + 0.5))) << "matrix " << static_cast<int>(m) << " channel " << c;
    }
  }
}

TEST(Yuv, RejectsOddSizesAndShortBuffers) {
  EXPECT_THROW(BgrToNv12(Uniform(3, 2, {0, 0, 0})), std::invalid_argument);
  EXPECT_THROW(Nv12ToBgr(std::vector<uint8_t>(10), 4, 2), std::invalid_argument);
}

}  // namespace
}  // namespace lightcap::sim
