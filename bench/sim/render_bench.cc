// Benchmarks of the sim/ renderers against the memory-bandwidth floor of an image of the same size.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "sim/render/bracket.h"
#include "sim/render/probe_renderer.h"
#include "sim/render/witness_renderer.h"
#include "sim/render/yuv.h"
#include "tests/sim/render/render_test_scenes.h"

namespace lightcap::sim {
namespace {

using testing::AcirclesPattern;
using testing::FullProbe;
using testing::MildWitness;

// The witness scene: the full 11 × 4 circle grid (30 mm circles) tilted at 1.3 m, six 40 mm markers.
WitnessSceneView WitnessScene() {
  const CalibrationPattern p = AcirclesPattern();
  WitnessSceneView scene;
  scene.pattern = PatternView{p, Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.35, 0.2, 0.1), Eigen::Vector3d(-0.15, -0.2, 1.3))};
  const Eigen::Vector3d colours[3] = {{0.8, 0.05, 0.04}, {0.05, 0.6, 0.08}, {0.04, 0.1, 0.75}};
  for (int k = 0; k < 6; ++k) {
    scene.markers.push_back({Eigen::Vector3d(0.25 + 0.08 * (k % 3), -0.1 + 0.1 * (k / 3), 1.1 + 0.05 * k), 0.04, colours[k % 3]});
  }
  return scene;
}

// Four lamps at 2–3.5 m, one of them 100° off the probe's axis.
std::vector<LampEmitter> Lamps() {
  std::vector<LampEmitter> lamps;
  const double thetas[4] = {10, 45, 75, 100}, dists[4] = {2.0, 2.5, 3.0, 3.5};
  for (int k = 0; k < 4; ++k) {
    const double t = thetas[k] * std::numbers::pi / 180, psi = 0.7 + 1.4 * k;
    LampEmitter l;
    l.center_world = dists[k] * Eigen::Vector3d(std::sin(t) * std::cos(psi), std::sin(t) * std::sin(psi), std::cos(t));
    l.radius_m = 0.08;
    l.brightness = 100.0 / (k + 1);
    lamps.push_back(l);
  }
  return lamps;
}

ProbeEnvironment DimEnvironment() {
  ProbeEnvironment env;
  env.zenith_rgb = Eigen::Vector3d(0.8, 0.9, 1.0) * 1e-5;
  env.horizon_rgb = Eigen::Vector3d(1.0, 0.95, 0.9) * 1.5e-5;
  env.floor_rgb = Eigen::Vector3d(0.5, 0.45, 0.4) * 1e-5;
  env.wall_variation = 0.3;
  return env;
}

// Single-threaded, so the ratios against the single-threaded baselines mean something on a shared machine.
struct SingleThread {
  SingleThread() { cv::setNumThreads(1); }
} single_thread;

// Baseline: cv::Mat::setTo of a 1920×1080 CV_8UC3 frame (6.2 MB), the memory-bandwidth floor.
void BM_Baseline_SetTo_1080p_8UC3(benchmark::State& state) {
  cv::Mat m(1080, 1920, CV_8UC3, cv::Scalar(0, 0, 0));  // touched once: no page faults in the loop
  for (auto _ : state) {
    m.setTo(cv::Scalar(17, 17, 17));
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_Baseline_SetTo_1080p_8UC3)->Unit(benchmark::kMillisecond);

void BM_WitnessFrame_1080p_Grid44_6Markers(benchmark::State& state) {
  const PixelRayMap map = PixelRayMap::Build(MildWitness());
  const WitnessSceneView scene = WitnessScene();
  const SensorNoise noise{state.range(0) ? 1.5 : 0.0, 0.0};
  uint64_t seed = 0;
  for (auto _ : state) {
    cv::Mat frame = RenderWitnessFrame(map, Rigid3d::Identity(), scene, noise, ++seed);
    benchmark::DoNotOptimize(frame.data);
  }
}
BENCHMARK(BM_WitnessFrame_1080p_Grid44_6Markers)->Arg(0)->Arg(1)->ArgName("noise")->Unit(benchmark::kMillisecond);

// One-time cost per camera: the PixelRayMap (2.1 M exact Unprojects).
void BM_PixelRayMap_Build_1080p(benchmark::State& state) {
  for (auto _ : state) {
    PixelRayMap map = PixelRayMap::Build(MildWitness());
    benchmark::DoNotOptimize(&map);
  }
}
BENCHMARK(BM_PixelRayMap_Build_1080p)->Unit(benchmark::kMillisecond);

void BM_BgrToNv12_1080p(benchmark::State& state) {
  const cv::Mat frame = RenderWitnessFrame(MildWitness(), Rigid3d::Identity(), WitnessScene(), SensorNoise{}, 0);
  for (auto _ : state) {
    std::vector<uint8_t> nv12 = BgrToNv12(frame);
    benchmark::DoNotOptimize(nv12.data());
  }
}
BENCHMARK(BM_BgrToNv12_1080p)->Unit(benchmark::kMillisecond);

// Baseline: cv::Mat::setTo of a 6000×4000 CV_32FC3 probe image (288 MB).
void BM_Baseline_SetTo_24MP_32FC3(benchmark::State& state) {
  cv::Mat m(4000, 6000, CV_32FC3, cv::Scalar(0, 0, 0));  // touched once: no page faults in the loop
  for (auto _ : state) {
    m.setTo(cv::Scalar(1e-5, 1e-5, 1e-5));
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_Baseline_SetTo_24MP_32FC3)->Unit(benchmark::kMillisecond);

// Baseline including the allocation a renderer pays: a fresh 288 MB Mat, memset.
void BM_Baseline_AllocMemset_24MP_32FC3(benchmark::State& state) {
  for (auto _ : state) {
    cv::Mat m(4000, 6000, CV_32FC3);
    std::memset(m.data, 0, m.total() * m.elemSize());
    benchmark::DoNotOptimize(m.data);
  }
}
BENCHMARK(BM_Baseline_AllocMemset_24MP_32FC3)->Unit(benchmark::kMillisecond);

void BM_ProbeHdr_24MP_4Lamps(benchmark::State& state) {
  const CameraIntrinsics probe = FullProbe();
  const std::vector<LampEmitter> lamps = Lamps();
  const ProbeEnvironment env = DimEnvironment();
  const SensorNoise noise{state.range(0) ? 1e-6 : 0.0, 0.0};
  uint64_t seed = 0;
  for (auto _ : state) {
    cv::Mat image = RenderProbeHdr(probe, Rigid3d::Identity(), lamps, env, noise, ++seed);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_ProbeHdr_24MP_4Lamps)->Arg(0)->Arg(1)->ArgName("noise")->Unit(benchmark::kMillisecond);

// The same into a reused 288 MB image (the session writer renders probe after probe).
void BM_ProbeHdr_24MP_4Lamps_Reused(benchmark::State& state) {
  const CameraIntrinsics probe = FullProbe();
  const std::vector<LampEmitter> lamps = Lamps();
  const ProbeEnvironment env = DimEnvironment();
  const SensorNoise noise{state.range(0) ? 1e-6 : 0.0, 0.0};
  cv::Mat image;
  uint64_t seed = 0;
  for (auto _ : state) {
    RenderProbeHdr(probe, Rigid3d::Identity(), lamps, env, noise, ++seed, {}, nullptr, &image);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_ProbeHdr_24MP_4Lamps_Reused)->Arg(0)->Arg(1)->ArgName("noise")->Unit(benchmark::kMillisecond);

void BM_ProbeFromPanorama_24MP(benchmark::State& state) {
  cv::Mat pano(512, 1024, CV_32FC3);
  cv::randu(pano, 0.0, 1.0);
  const CameraIntrinsics probe = FullProbe();
  for (auto _ : state) {
    cv::Mat image = RenderProbeFromPanorama(probe, Rigid3d::Identity(), pano);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_ProbeFromPanorama_24MP)->Unit(benchmark::kMillisecond);

void BM_ExposeBracket_24MP_8bit(benchmark::State& state) {
  const cv::Mat radiance = RenderProbeHdr(FullProbe(), Rigid3d::Identity(), Lamps(), DimEnvironment(), SensorNoise{}, 0);
  CameraResponse response;
  response.gain = 1e4;
  for (auto _ : state) {
    cv::Mat ldr = ExposeBracket(radiance, 1.0 / 250, response);
    benchmark::DoNotOptimize(ldr.data);
  }
}
BENCHMARK(BM_ExposeBracket_24MP_8bit)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lightcap::sim
