// Probe registration, 200 probes × 6 witnesses × 30 frames (the default studio's rig and cameras): lightcap's
// EstimateRigPose (identity by geometry, triangulation + Ceres refinement, pose on the reprojection error, covariance)
// against an OpenCV chain on the same observations: cv::undistortPoints, cv::triangulatePoints from the two
// cameras that see each marker best, repeated colours paired by trying every permutation, Kabsch (no refinement, no
// covariance). docs/performance.md.
//
// Counters: probes_per_s, worst pos_err_mm / rot_err_deg over the probes, failed probes.
#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "common/geometry/rotation.h"
#include "host/register/rig_registration.h"

namespace lightcap::reg {
namespace {

constexpr int kProbes = 200;
constexpr int kFrames = 30;  // 1 s at 30 fps: the default window
constexpr double kSigmaPx = 0.3;

struct Scene {
  Rig rig;
  std::vector<WitnessCamera> cams;
  std::vector<Rigid3d> truth;                           // T_world_rig per probe
  std::vector<std::vector<MarkerObservation>> windows;  // per probe
};

// Camera at `centre` looking at `target`, world z up (OpenCV camera frame: x right, y down, z forward).
Rigid3d LookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return Rigid3d(Eigen::Quaterniond(R), centre);
}

const Scene& TheScene() {
  static const Scene scene = [] {
    Scene s;
    for (const char* name : {"red", "yellow", "green", "blue"}) {
      MarkerColorClass c;
      c.name = name;
      s.rig.color_classes.push_back(c);
    }
    s.rig.markers = {{"r0", "red", {0.25, 0, 0}, 0.05},
                     {"y0", "yellow", {0, 0.25, 0.04}, 0.05},
                     {"g0", "green", {-0.25, 0, 0.08}, 0.05},
                     {"b0", "blue", {0, -0.25, 0.12}, 0.05},
                     {"r1", "red", {0.1, -0.1, 0.3}, 0.05}};
    for (int c = 0; c < 6; ++c) {
      const double a = M_PI / 6 + c * M_PI / 3;
      WitnessCamera w;
      w.id = "w" + std::to_string(c);
      w.intrinsics.model = PinholeBrownConrady{};
      w.intrinsics.width = 1920;
      w.intrinsics.height = 1080;
      w.intrinsics.params = {1150, 1150, 959.5, 539.5, -0.12, 0.05, 0.0002, -0.0001, -0.01};
      w.T_world_cam = LookAt({3.5 * std::cos(a), 3.0 * std::sin(a), 2.5}, {0, 0, 0.6});
      s.cams.push_back(w);
    }
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> ux(-2.0, 2.0), uy(-1.6, 1.6), uz(1.0, 1.8), ua(-0.17, 0.17),
        uyaw(-M_PI, M_PI);
    std::normal_distribution<double> noise(0, kSigmaPx);
    for (int k = 0; k < kProbes; ++k) {
      const Rigid3d T(AngleAxisToQuaternion({0, 0, uyaw(rng)}) * AngleAxisToQuaternion({ua(rng), ua(rng), 0}),
                      {ux(rng), uy(rng), uz(rng)});
      s.truth.push_back(T);
      std::vector<MarkerObservation> window;
      for (int f = 0; f < kFrames; ++f) {
        for (int c = 0; c < 6; ++c) {
          for (const RigMarker& m : s.rig.markers) {
            const auto uv = Project(s.cams[c].intrinsics, s.cams[c].T_world_cam.Inverse() * (T * m.position_rig_m));
            if (!uv || uv->x() < 0 || uv->y() < 0 || uv->x() > 1919 || uv->y() > 1079) continue;
            MarkerObservation o;
            o.camera = c;
            o.color_class = m.color_class;
            o.uv_px = *uv + Eigen::Vector2d(noise(rng), noise(rng));
            o.sigma_px = kSigmaPx;
            o.capture_timestamp_ns = int64_t{100'000'000} * (k * 20 + f);
            o.frame_index = static_cast<uint64_t>(k * 20 + f);
            window.push_back(o);
          }
        }
      }
      s.windows.push_back(std::move(window));
    }
    return s;
  }();
  return scene;
}

void Errors(const std::vector<Rigid3d>& estimate, const std::vector<bool>& ok, benchmark::State& state) {
  const Scene& s = TheScene();
  double pos = 0, rot = 0;
  int failed = 0;
  for (int k = 0; k < kProbes; ++k) {
    if (!ok[k]) {
      ++failed;
      continue;
    }
    pos = std::max(pos, TranslationError(estimate[k], s.truth[k]) * 1e3);
    rot = std::max(rot, RotationErrorDeg(estimate[k], s.truth[k]));
  }
  state.counters["pos_err_mm"] = pos;
  state.counters["rot_err_deg"] = rot;
  state.counters["failed"] = failed;
  // Probes per second of wall time; the time per probe is its inverse (also Time / 200).
  state.counters["probes_per_s"] = benchmark::Counter(kProbes, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_LightcapRegister200Probes(benchmark::State& state) {
  const Scene& s = TheScene();
  std::vector<Rigid3d> est(kProbes);
  std::vector<bool> ok(kProbes);
  for (auto _ : state) {
    for (int k = 0; k < kProbes; ++k) {
      const RigPoseEstimate e = EstimateRigPose(s.rig, s.cams, s.windows[k], {});
      est[k] = e.T_world_rig;
      ok[k] = e.ok;
    }
  }
  Errors(est, ok, state);
}

// The OpenCV chain on one probe's window.
bool OpenCvRegister(const Scene& s, const std::vector<MarkerObservation>& obs, Rigid3d* T) {
  const int nc = static_cast<int>(s.cams.size());
  // Per camera and class: the detections of each frame in raster order, averaged over the frames index-wise.
  std::map<std::pair<int, std::string>, std::vector<std::vector<cv::Point2d>>> per;
  std::map<std::pair<int, std::string>, std::map<uint64_t, std::vector<cv::Point2d>>> frames;
  for (const MarkerObservation& o : obs)
    frames[{o.camera, o.color_class}][o.frame_index].push_back({o.uv_px.x(), o.uv_px.y()});
  std::map<std::pair<int, std::string>, std::vector<cv::Point2d>> mean;
  for (auto& [key, fs] : frames) {
    std::vector<cv::Point2d> sum;
    int n = 0;
    for (auto& [f, pts] : fs) {
      std::sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
      if (sum.empty()) sum.assign(pts.size(), {0, 0});
      if (pts.size() != sum.size()) continue;
      for (std::size_t i = 0; i < pts.size(); ++i) sum[i] += pts[i];
      ++n;
    }
    for (auto& p : sum) p *= 1.0 / n;
    // Undistort to normalised coordinates.
    const auto& K = s.cams[key.first].intrinsics.params;
    const cv::Matx33d Km(K[0], 0, K[2], 0, K[1], K[3], 0, 0, 1);
    const cv::Vec<double, 5> D(K[4], K[5], K[6], K[7], K[8]);
    std::vector<cv::Point2d> und;
    cv::undistortPoints(sum, und, Km, D);
    mean[key] = und;
  }
  auto projection = [&](int c) {
    const Rigid3d Tc = s.cams[c].T_world_cam.Inverse();
    const Eigen::Matrix3d R = Tc.rotation.toRotationMatrix();
    cv::Mat P(3, 4, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) P.at<double>(i, j) = R(i, j);
      P.at<double>(i, 3) = Tc.translation(i);
    }
    return P;
  };
  // Per class: 3-D points from the first two cameras that see the class with the same count of detections, each
  // permutation of the second camera's detections tried and the smallest reprojection kept.
  std::map<std::string, std::vector<Eigen::Vector3d>> points;
  for (const MarkerColorClass& cls : s.rig.color_classes) {
    std::vector<int> seen;
    for (int c = 0; c < nc; ++c) {
      auto it = mean.find({c, cls.name});
      if (it != mean.end() && !it->second.empty() &&
          (seen.empty() || it->second.size() == mean[{seen[0], cls.name}].size()))
        seen.push_back(c);
    }
    if (seen.size() < 2) continue;
    const auto& a = mean[{seen[0], cls.name}];
    std::vector<cv::Point2d> b = mean[{seen[1], cls.name}];
    std::sort(b.begin(), b.end(), [](auto& p, auto& q) { return p.x != q.x ? p.x < q.x : p.y < q.y; });
    double best = 1e300;
    std::vector<Eigen::Vector3d> best_pts;
    do {
      cv::Mat X;
      cv::triangulatePoints(projection(seen[0]), projection(seen[1]), a, b, X);
      std::vector<Eigen::Vector3d> pts;
      double err = 0;
      for (int i = 0; i < X.cols; ++i) {
        const double w = X.at<double>(3, i);
        const Eigen::Vector3d p(X.at<double>(0, i) / w, X.at<double>(1, i) / w, X.at<double>(2, i) / w);
        pts.push_back(p);
        for (int c : {seen[0], seen[1]}) {
          const Eigen::Vector3d q = s.cams[c].T_world_cam.Inverse() * p;
          const cv::Point2d& m = c == seen[0] ? a[i] : b[i];
          err += std::hypot(q.x() / q.z() - m.x, q.y() / q.z() - m.y);
        }
      }
      if (err < best) {
        best = err;
        best_pts = pts;
      }
    } while (
        std::next_permutation(b.begin(), b.end(), [](auto& p, auto& q) { return p.x != q.x ? p.x < q.x : p.y < q.y; }));
    points[cls.name] = best_pts;
  }
  // Kabsch over every assignment of a class's points to its markers (all permutations), smallest residual kept.
  std::vector<int> order(s.rig.markers.size());
  std::iota(order.begin(), order.end(), 0);
  double best = 1e300;
  bool found = false;
  do {
    std::map<std::string, int> next;
    std::vector<Eigen::Vector3d> src, dst;
    for (int m : order) {
      const RigMarker& mk = s.rig.markers[m];
      auto it = points.find(mk.color_class);
      const int i = next[mk.color_class]++;
      if (it == points.end() || i >= static_cast<int>(it->second.size())) continue;
      src.push_back(mk.position_rig_m);
      dst.push_back(it->second[i]);
    }
    if (src.size() < 3) continue;
    Eigen::Matrix3Xd S(3, src.size()), D(3, src.size());
    for (std::size_t i = 0; i < src.size(); ++i) S.col(i) = src[i], D.col(i) = dst[i];
    const Eigen::Matrix4d M = Eigen::umeyama(S, D, false);
    const double r = ((M.topLeftCorner<3, 3>() * S).colwise() + M.topRightCorner<3, 1>() - D).norm();
    if (r < best) {
      best = r;
      Rigid3d fit;
      if (Rigid3d::FromMatrix4(M, &fit)) {
        *T = fit;
        found = true;
      }
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return found;
}

void BM_OpenCvTriangulateKabsch200Probes(benchmark::State& state) {
  const Scene& s = TheScene();
  std::vector<Rigid3d> est(kProbes);
  std::vector<bool> ok(kProbes);
  for (auto _ : state) {
    for (int k = 0; k < kProbes; ++k) {
      Rigid3d T;
      ok[k] = OpenCvRegister(s, s.windows[k], &T);
      est[k] = T;
    }
  }
  Errors(est, ok, state);
}

BENCHMARK(BM_LightcapRegister200Probes)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_OpenCvTriangulateKabsch200Probes)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace lightcap::reg

BENCHMARK_MAIN();
