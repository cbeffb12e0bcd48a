// The edge's marker detector on NV12 against the best OpenCV composition, the naive one, and a frame copy.
//
// One thread (cv::setNumThreads(1)), frames of 1920×1080 and 4056×3040 with six coloured discs of the four default
// colour classes on a textured grey background (tests/edge/detect_synthetic.h), 11 and 23 px radius. Baselines:
//   opencv_contours:  NV12 → BGR (cvtColor), → HSV (COLOR_BGR2HSV_FULL), inRange per class (red: two ranges),
//                     findContours(RETR_EXTERNAL) + moments per contour: the best OpenCV composition found;
//   opencv_ccstats:   the same masks, connectedComponentsWithStats per class (the naive composition);
//   memcpy:           a copy of the NV12 frame (the memory-bandwidth limit).
// The pattern detector's cost per frame (EdgePatternDetector on the Y plane of a frame showing the 4×11 grid) is
// measured here too.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "edge/detect/edge_pattern_detector.h"
#include "edge/detect/marker_detector.h"
#include "tests/edge/detect_synthetic.h"

namespace lightcap::edge {
namespace {

struct BenchFrame {
  int width = 0, height = 0;
  std::vector<uint8_t> nv12;
};

// Copies of a frame filling ~96 MB, more than any cache here: cycling through them, every frame comes from
// memory as a camera's DMA buffer does ("cold"); one copy used again and again stays in the caches ("hot").
std::vector<std::vector<uint8_t>> ColdPool(const BenchFrame& f) {
  const std::size_t n = std::max<std::size_t>(2, (96u << 20) / f.nv12.size());
  return std::vector<std::vector<uint8_t>>(n, f.nv12);
}

const BenchFrame& Frame(int width) {
  static BenchFrame frames[2];
  BenchFrame& f = frames[width == 1920 ? 0 : 1];
  if (f.width != 0) return f;
  f.width = width;
  f.height = width == 1920 ? 1080 : 3040;
  const double scale = width / 1920.0, radius = 11.0 * scale;
  std::vector<testing::SyntheticDisc> discs;
  for (int k = 0; k < 6; ++k) {
    testing::SyntheticDisc d;
    d.x = (300.0 + 260.0 * k) * scale + 0.3;
    d.y = (300.0 + 90.0 * (k % 3)) * scale + 0.6;
    d.radius_px = radius;
    testing::ClassColour(k % 4, d.rgb);
    discs.push_back(d);
  }
  const std::vector<uint8_t> bgr = testing::DrawDiscs(f.width, f.height, discs, 3);
  FrameView view;
  std::string why;
  (void)MakeFrameView(PixelFormat::kBgr, bgr.data(), bgr.size(), f.width, f.height, 0, &view, &why);
  f.nv12.resize(static_cast<std::size_t>(f.width) * f.height * 3 / 2);
  ConvertBgrToNv12(view, YuvMatrix::kBt601Limited, f.nv12.data());
  return f;
}

FrameView Nv12View(const BenchFrame& f, const std::vector<uint8_t>& nv12) {
  FrameView view;
  std::string why;
  (void)MakeFrameView(PixelFormat::kNv12, nv12.data(), nv12.size(), f.width, f.height, 0, &view, &why);
  return view;
}

void BM_LightcapDetectorNv12(benchmark::State& state) {
  cv::setNumThreads(1);
  const BenchFrame& f = Frame(static_cast<int>(state.range(0)));
  const std::vector<std::vector<uint8_t>> pool = state.range(1) ? ColdPool(f) : std::vector<std::vector<uint8_t>>{f.nv12};
  std::vector<FrameView> views;
  for (const std::vector<uint8_t>& p : pool) views.push_back(Nv12View(f, p));
  std::optional<MarkerDetector> detector = MarkerDetector::Create(testing::DefaultColorClasses(), {}, nullptr);
  std::vector<MarkerDetection> out;
  std::string why;
  std::size_t k = 0;
  for (auto _ : state) {
    if (!detector->Detect(views[k], &out, &why)) state.SkipWithError(why.c_str());
    k = (k + 1) % views.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["markers"] = static_cast<double>(out.size());
}

// HSV (FULL: hue 0–255 for 0–360°) ranges of the default classes: saturation ≥ 0.5, value ≥ 0.25.
std::vector<cv::Mat> OpenCvMasks(const BenchFrame& f, cv::Mat* bgr, cv::Mat* hsv, std::vector<cv::Mat>* masks) {
  const cv::Mat yuv(f.height * 3 / 2, f.width, CV_8UC1, const_cast<uint8_t*>(f.nv12.data()));
  cv::cvtColor(yuv, *bgr, cv::COLOR_YUV2BGR_NV12);
  cv::cvtColor(*bgr, *hsv, cv::COLOR_BGR2HSV_FULL);
  const auto h = [](double deg) { return std::round(deg * 256.0 / 360.0); };
  masks->resize(5);
  cv::inRange(*hsv, cv::Scalar(h(340), 128, 64), cv::Scalar(255, 255, 255), (*masks)[0]);
  cv::inRange(*hsv, cv::Scalar(0, 128, 64), cv::Scalar(h(20) - 1, 255, 255), (*masks)[4]);
  cv::bitwise_or((*masks)[0], (*masks)[4], (*masks)[0]);
  cv::inRange(*hsv, cv::Scalar(h(40), 128, 64), cv::Scalar(h(70) - 1, 255, 255), (*masks)[1]);
  cv::inRange(*hsv, cv::Scalar(h(100), 128, 64), cv::Scalar(h(150) - 1, 255, 255), (*masks)[2]);
  cv::inRange(*hsv, cv::Scalar(h(200), 128, 64), cv::Scalar(h(250) - 1, 255, 255), (*masks)[3]);
  return std::vector<cv::Mat>(masks->begin(), masks->begin() + 4);
}

void BM_OpenCvContours(benchmark::State& state) {
  cv::setNumThreads(1);
  const BenchFrame& f = Frame(static_cast<int>(state.range(0)));
  cv::Mat bgr, hsv;
  std::vector<cv::Mat> masks;
  std::vector<std::vector<cv::Point>> contours;
  int found = 0;
  for (auto _ : state) {
    found = 0;
    for (const cv::Mat& mask : OpenCvMasks(f, &bgr, &hsv, &masks)) {
      cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      for (const std::vector<cv::Point>& c : contours) {
        const cv::Moments m = cv::moments(c);
        if (m.m00 >= 12.0) ++found;
        benchmark::DoNotOptimize(m.m10);
      }
    }
  }
  state.counters["markers"] = found;
}

void BM_OpenCvConnectedComponents(benchmark::State& state) {
  cv::setNumThreads(1);
  const BenchFrame& f = Frame(static_cast<int>(state.range(0)));
  cv::Mat bgr, hsv, labels, stats, centroids;
  std::vector<cv::Mat> masks;
  int found = 0;
  for (auto _ : state) {
    found = 0;
    for (const cv::Mat& mask : OpenCvMasks(f, &bgr, &hsv, &masks)) {
      const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
      for (int k = 1; k < n; ++k) found += stats.at<int>(k, cv::CC_STAT_AREA) >= 12;
    }
  }
  state.counters["markers"] = found;
}

void BM_MemcpyNv12(benchmark::State& state) {
  const BenchFrame& f = Frame(static_cast<int>(state.range(0)));
  const std::vector<std::vector<uint8_t>> pool = state.range(1) ? ColdPool(f) : std::vector<std::vector<uint8_t>>{f.nv12};
  std::vector<uint8_t> copy(f.nv12.size());
  std::size_t k = 0;
  for (auto _ : state) {
    std::memcpy(copy.data(), pool[k].data(), f.nv12.size());
    k = (k + 1) % pool.size();
    benchmark::DoNotOptimize(copy.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(f.nv12.size()));
}

// The 4×11 asymmetric circle grid (20 px spacing, 26 px circles at 1080p; scaled at 4056) on the Y plane.
void BM_PatternDetectorY(benchmark::State& state) {
  cv::setNumThreads(1);
  const int width = static_cast<int>(state.range(0)), height = width == 1920 ? 1080 : 3040;
  const double scale = width / 1920.0;
  const std::vector<uint8_t> bgr =
      testing::DrawCircleGrid(width, height, 11, 4, 40 * scale, 26 * scale, 600 * scale, 250 * scale, 5);
  std::vector<uint8_t> nv12(static_cast<std::size_t>(width) * height * 3 / 2);
  FrameView view;
  std::string why;
  (void)MakeFrameView(PixelFormat::kBgr, bgr.data(), bgr.size(), width, height, 0, &view, &why);
  ConvertBgrToNv12(view, YuvMatrix::kBt601Limited, nv12.data());
  (void)MakeFrameView(PixelFormat::kNv12, nv12.data(), nv12.size(), width, height, 0, &view, &why);
  CalibrationPattern pattern;
  pattern.kind = PatternKind::kAsymmetricCircles;
  pattern.rows = 11, pattern.cols = 4, pattern.spacing_m = 0.02, pattern.circle_diameter_m = 0.013;
  EdgePatternDetector detector(pattern, {});
  bool found = false;
  for (auto _ : state) found = detector.Detect(view).found;
  state.counters["found"] = found;
}

// Args: width, cold (1: frames cycled through ~96 MB of copies, as from a camera; 0: one frame, cache-hot).
BENCHMARK(BM_LightcapDetectorNv12)->Args({1920, 0})->Args({1920, 1})->Args({4056, 0})->Args({4056, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvContours)->Arg(1920)->Arg(4056)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvConnectedComponents)->Arg(1920)->Arg(4056)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MemcpyNv12)->Args({1920, 0})->Args({1920, 1})->Args({4056, 0})->Args({4056, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PatternDetectorY)->Arg(1920)->Arg(4056)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lightcap::edge
