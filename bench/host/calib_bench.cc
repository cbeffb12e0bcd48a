// Multi-camera calibration, 16 cameras × 100 views: lightcap's bundle adjustment against OpenCV's calibrateCamera per
// camera + stereoCalibrate chain, on the same synthetic observations (docs/performance.md).
//
// Counters: rms_px (reprojection RMS over all points), pos_err_mm / rot_err_deg (worst camera, poses relative to
// camera 0, so both methods are compared in the same gauge), cameras, points.
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <map>
#include <queue>

#include "common/geometry/rotation.h"
#include "host/calib/calibrator.h"
#include "host/calib/synthetic_scene.h"

namespace lightcap::calib {
namespace {

const SyntheticScene& Scene() {
  static const SyntheticScene scene = [] {
    SyntheticSceneOptions o;
    o.num_cameras = 16;
    o.num_views = 100;
    o.ring_radius_m = 3.5;
    o.noise_sigma_px = 0.2;
    o.seed = 2024;
    return MakeSyntheticScene(o);
  }();
  return scene;
}

int NumPoints(const CalibrationData& data) {
  int n = 0;
  for (const PatternObservation& o : data.observations) n += static_cast<int>(o.point_ids.size());
  return n;
}

// Worst rotation (degrees) and position (mm) error of T_cam0_cam over the cameras.
void PoseErrors(const std::vector<Rigid3d>& T_world_cam, const std::vector<Rigid3d>& truth, double* rot_deg,
                double* pos_mm) {
  *rot_deg = *pos_mm = 0;
  const Rigid3d E0 = T_world_cam[0].Inverse(), T0 = truth[0].Inverse();
  for (std::size_t c = 1; c < truth.size(); ++c) {
    const Rigid3d e = E0 * T_world_cam[c], t = T0 * truth[c];
    *rot_deg = std::max(*rot_deg, RotationAngle(e.rotation, t.rotation) * 180 / M_PI);
    *pos_mm = std::max(*pos_mm, (e.translation - t.translation).norm() * 1e3);
  }
}

void BM_LightcapCalibrate(benchmark::State& state) {
  const SyntheticScene& scene = Scene();
  CalibrationResult r;
  for (auto _ : state) {
    r = Calibrate(scene.data);
    benchmark::DoNotOptimize(r.summary.final_cost);
  }
  double rot = 0, pos = 0;
  PoseErrors(r.estimate.T_world_cam, scene.truth.T_world_cam, &rot, &pos);
  state.counters["rms_px"] = r.summary.rms_px;
  state.counters["rot_err_deg"] = rot;
  state.counters["pos_err_mm"] = pos;
  state.counters["cameras"] = scene.data.NumCameras();
  state.counters["points"] = NumPoints(scene.data);
}

// The final bundle adjustment alone (with covariance), from the initialisation.
void BM_LightcapBundleAdjustment(benchmark::State& state) {
  const SyntheticScene& scene = Scene();
  static const CalibrationResult init = Calibrate(scene.data);
  BundleAdjustmentOptions options = CalibrationOptions::DefaultBundleAdjustment();
  options.compute_covariance = state.range(0) != 0;
  BundleAdjustmentSummary s;
  CalibrationEstimate estimate;
  for (auto _ : state) {
    estimate = init.initial_estimate;
    s = BundleAdjust(scene.data, options, &estimate);
    benchmark::DoNotOptimize(s.final_cost);
  }
  double rot = 0, pos = 0;
  PoseErrors(estimate.T_world_cam, scene.truth.T_world_cam, &rot, &pos);
  state.counters["rms_px"] = s.rms_px;
  state.counters["rot_err_deg"] = rot;
  state.counters["pos_err_mm"] = pos;
  state.counters["iterations"] = s.iterations;
}

// Baseline: OpenCV 4.6, calibrateCamera per camera (5 coefficients, its own initialisation), then stereoCalibrate
// with fixed intrinsics along a breadth-first tree from camera 0 over the camera pairs with most shared views.
void BM_OpenCvCalibrateAndStereoChain(benchmark::State& state) {
  const SyntheticScene& scene = Scene();
  const CalibrationData& data = scene.data;
  const int nc = data.NumCameras();
  std::vector<std::map<int, const PatternObservation*>> by_view(nc);
  for (const PatternObservation& o : data.observations) by_view[o.camera][o.view] = &o;
  const cv::Size size(data.cameras[0].width, data.cameras[0].height);
  auto points = [&](const PatternObservation& o, std::vector<cv::Point3f>* object, std::vector<cv::Point2f>* image) {
    for (std::size_t i = 0; i < o.point_ids.size(); ++i) {
      const Eigen::Vector3d& p = data.object_points[o.point_ids[i]];
      object->emplace_back(p.x(), p.y(), p.z());
      image->emplace_back(o.image_points[i].x(), o.image_points[i].y());
    }
  };
  std::vector<Rigid3d> T_world_cam(nc);
  double sum_sq = 0;
  long count = 0;
  for (auto _ : state) {
    std::vector<cv::Mat> K(nc), D(nc);
    sum_sq = 0;
    count = 0;
    for (int c = 0; c < nc; ++c) {
      std::vector<std::vector<cv::Point3f>> object;
      std::vector<std::vector<cv::Point2f>> image;
      for (const auto& [v, o] : by_view[c]) {
        object.emplace_back();
        image.emplace_back();
        points(*o, &object.back(), &image.back());
      }
      std::vector<cv::Mat> rv, tv;
      const double rms = cv::calibrateCamera(object, image, size, K[c], D[c], rv, tv);
      long n = 0;
      for (const auto& v : object) n += static_cast<long>(v.size());
      sum_sq += rms * rms * n;
      count += n;
    }
    // Breadth-first tree over shared views.
    std::vector<bool> placed(nc, false);
    placed[0] = true;
    T_world_cam[0] = Rigid3d::Identity();
    std::queue<int> queue;
    queue.push(0);
    while (!queue.empty()) {
      const int a = queue.front();
      queue.pop();
      for (int b = 0; b < nc; ++b) {
        if (placed[b]) continue;
        std::vector<std::vector<cv::Point3f>> object;
        std::vector<std::vector<cv::Point2f>> ia, ib;
        for (const auto& [v, oa] : by_view[a]) {
          const auto it = by_view[b].find(v);
          if (it == by_view[b].end()) continue;
          // stereoCalibrate needs the same points in both images: the common ids.
          std::map<int, Eigen::Vector2d> pa;
          for (std::size_t i = 0; i < oa->point_ids.size(); ++i) pa[oa->point_ids[i]] = oa->image_points[i];
          object.emplace_back();
          ia.emplace_back();
          ib.emplace_back();
          for (std::size_t i = 0; i < it->second->point_ids.size(); ++i) {
            const auto p = pa.find(it->second->point_ids[i]);
            if (p == pa.end()) continue;
            const Eigen::Vector3d& X = data.object_points[p->first];
            object.back().emplace_back(X.x(), X.y(), X.z());
            ia.back().emplace_back(p->second.x(), p->second.y());
            ib.back().emplace_back(it->second->image_points[i].x(), it->second->image_points[i].y());
          }
          if (object.back().size() < 6) {
            object.pop_back();
            ia.pop_back();
            ib.pop_back();
          }
        }
        if (object.size() < 3) continue;
        cv::Mat R, T, E, F;
        cv::stereoCalibrate(object, ia, ib, K[a], D[a], K[b], D[b], size, R, T, E, F, cv::CALIB_FIX_INTRINSIC);
        Eigen::Matrix3d Re;
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) Re(i, j) = R.at<double>(i, j);
        }
        const Rigid3d T_b_a(Eigen::Quaterniond(Re), Eigen::Vector3d(T.at<double>(0), T.at<double>(1), T.at<double>(2)));
        T_world_cam[b] = T_world_cam[a] * T_b_a.Inverse();
        placed[b] = true;
        queue.push(b);
      }
    }
    benchmark::DoNotOptimize(T_world_cam);
  }
  double rot = 0, pos = 0;
  PoseErrors(T_world_cam, scene.truth.T_world_cam, &rot, &pos);
  state.counters["rms_px"] = std::sqrt(sum_sq / count);  // per-camera calibrateCamera RMS (its own poses)
  state.counters["rot_err_deg"] = rot;
  state.counters["pos_err_mm"] = pos;
  state.counters["cameras"] = nc;
  state.counters["points"] = NumPoints(data);
}

BENCHMARK(BM_LightcapCalibrate)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_LightcapBundleAdjustment)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_OpenCvCalibrateAndStereoChain)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace lightcap::calib
