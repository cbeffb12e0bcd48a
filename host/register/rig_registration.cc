// Probe registration: witness marker centroids → rays → identities → triangulated markers → rig pose + covariance.
#include "host/register/rig_registration.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>

#include "common/base/error.h"
#include "common/geometry/rotation.h"
#include "host/register/rig_costs.h"
#include "host/register/rig_geometry.h"
#include "host/register/sphere_centroid.h"
#include "host/register/still_window.h"
#include "host/solve/pose_manifold.h"
#include "host/solve/reprojection_cost.h"
#include "host/solve/solver_options.h"

namespace lightcap::reg {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Two rays of one colour "meet" (are hypothesised to see the same marker) when they pass within this distance. It
// must cover the witnesses' calibration error at the rig's distance (a 0.05° pose error is 3.5 mm at 4 m, position
// σ ~1 mm) and the centroid noise (0.3 px ≈ 1 mm at 4 m), yet stay well below the 5-cm-plus spacing of the markers.
constexpr double kRayMeetTolerance_m = 0.02;
// The largest Kabsch residual of a marker for an assignment to count as the rig: the linear triangulations it is
// made from are good to a few mm (as above); a wrong identity is off by the marker spacing (≥ 0.1 m).
constexpr double kKabschTolerance_m = 0.01;
// Markers closer than this to one line leave the roll about it unobservable (docs/formats.md "Rig": 1 mm).
constexpr double kCollinear_m = 1e-3;
// Detections of one colour in consecutive frames of a camera belong to one track when they lie within
// max(kTrackLinkSigmas·σ, kTrackLinkMinPx): centroid noise is σ per axis, so 5σ links a still marker's detections
// with certainty while a marker moving faster than ~2 px per frame starts new tracks.
constexpr double kTrackLinkSigmas = 5.0;
constexpr double kTrackLinkMinPx = 2.0;
// A motion between the two halves of the window is "significant" when the pose difference's χ²(6) under the
// halves' measurement covariances exceeds this (p ≈ 3e-5), so noise alone never fails a capture.
constexpr double kMotionChi2 = 30.0;
constexpr int kMaxCandidatesPerClass = 6;
constexpr int kMaxAssignments = 20000;
// Huber scale of the pose refinement, in σ of the whitened 2-D residual.
constexpr double kHuberSigma = 3.0;

bool Finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

// A length for messages, e.g. Length(0.0142, "mm") = "14.2 mm" (units "mm" or "cm").
std::string Length(double m, const char* unit) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f %s", unit[0] == 'c' ? m * 1e2 : m * 1e3, unit);
  return buf;
}

// The one-line problem of a capture whose rig moved by motion_m over the window.
std::string MovedProblem(double motion_m, const RegistrationOptions& options) {
  return "the rig moved " + Length(motion_m, "mm") + " during the capture window (limit " +
         Length(options.max_motion_m, "mm") + ")";
}

// One usable observation (a finite centroid of a colour on the rig).
struct Prep {
  int obs = -1;
  int cam = -1;
  int cls = -1;
  int track = -1;
  bool rejected = false;
};

struct Track {
  int cam = -1;
  int cls = -1;
  std::vector<int> preps;
  Eigen::Vector2d last_uv = Eigen::Vector2d::Zero();
  uint64_t last_frame = 0;
  Eigen::Vector3d dir = Eigen::Vector3d::UnitZ();  // world ray of the track's mean centroid, unit
  bool steady = false;
  bool valid = true;  // its mean centroid is in the camera model's domain
};

struct Candidate {
  int cls = -1;
  std::vector<int> tracks;  // sorted
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double spread = 0;  // RMS ray distance, m
};

// The pre-computed per-camera data of one EstimateRigPose call.
struct CameraBlocks {
  std::vector<solve::PoseBlock> pose;
  std::vector<Eigen::Vector3d> centre;
};

// 3 or 6 parameters: the normal equations are tiny. Converged when a step changes the pose by < 1e-9 relative
// (≈ 3 nm at 3 m, ≪ its σ) or the cost by < 1e-10.
ceres::Solver::Options SmallSolverOptions() {
  return solve::DenseSolverOptions(ceres::DENSE_NORMAL_CHOLESKY, 30, {1e-10, 1e-12, 1e-9});
}

// Everything of one estimate, plus the measurement-only covariance for motion tests.
struct CoreResult {
  RigPoseEstimate estimate;
  Mat6 measurement_covariance = Mat6::Zero();
  bool had_unsteady = false;
  bool camera_problem = false;  // failed for too few cameras: no point in a per-frame retry
};

std::string CameraList(const std::vector<WitnessCamera>& cams, const std::set<int>& ids) {
  std::string s;
  for (int c : ids) s += (s.empty() ? "" : ", ") + cams[c].id;
  return s;
}

CoreResult Core(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                const std::vector<MarkerObservation>& obs, const std::vector<int>& subset,
                const RegistrationOptions& options, bool check_motion) {
  CoreResult out;
  RigPoseEstimate& e = out.estimate;
  const int num_markers = static_cast<int>(rig.markers.size());
  e.marker_world.assign(num_markers, Eigen::Vector3d::Zero());
  e.marker_found.assign(num_markers, false);
  auto fail = [&](const std::string& problem) {
    e.ok = false;
    e.problem = problem;
    e.used.clear();
    e.residual_px.clear();
    e.T_world_rig = Rigid3d();
    e.covariance.setZero();
    for (auto& p : e.marker_world) p.setZero();
    e.marker_found.assign(num_markers, false);
    return out;
  };

  // Classes.
  std::map<std::string, int> class_of;
  std::vector<std::vector<int>> markers_of_class;
  for (const RigMarker& m : rig.markers) {
    if (!class_of.count(m.color_class)) {
      class_of[m.color_class] = static_cast<int>(markers_of_class.size());
      markers_of_class.emplace_back();
    }
    markers_of_class[class_of[m.color_class]].push_back(static_cast<int>(&m - rig.markers.data()));
  }

  // 1. Usable detections.
  std::vector<Prep> preps;
  std::map<int, std::set<uint64_t>> frames_of_cam;
  for (int i : subset) {
    const MarkerObservation& o = obs[i];
    const auto cls = class_of.find(o.color_class);
    if (cls == class_of.end()) {
      e.rejected.push_back({i, "colour class '" + o.color_class + "' is not on the rig"});
      continue;
    }
    if (!o.uv_px.allFinite() || !(o.sigma_px > 0) || !std::isfinite(o.sigma_px)) {
      e.rejected.push_back({i, "not a finite centroid with σ > 0"});
      continue;
    }
    Prep p;
    p.obs = i;
    p.cam = o.camera;
    p.cls = cls->second;
    preps.push_back(p);
    frames_of_cam[o.camera].insert(o.frame_index);
  }

  // 2. Tracks per camera and class (preps are in time order: obs are sorted by time).
  std::vector<Track> tracks;
  std::map<std::pair<int, int>, std::vector<int>> tracks_of;  // (camera, class) → its tracks
  for (int pi = 0; pi < static_cast<int>(preps.size()); ++pi) {
    Prep& p = preps[pi];
    const MarkerObservation& o = obs[p.obs];
    const double link = std::max(kTrackLinkMinPx, kTrackLinkSigmas * o.sigma_px);
    int best = -1;
    double best_d = link;
    std::vector<int>& same = tracks_of[{p.cam, p.cls}];
    for (int t : same) {
      const Track& tr = tracks[t];
      if (tr.last_frame == o.frame_index) continue;
      const double d = (tr.last_uv - o.uv_px).norm();
      if (d <= best_d) {
        best_d = d;
        best = t;
      }
    }
    if (best < 0) {
      best = static_cast<int>(tracks.size());
      tracks.push_back(Track{p.cam, p.cls, {}, {}, 0, Eigen::Vector3d::UnitZ(), false, true});
      same.push_back(best);
    }
    Track& tr = tracks[best];
    tr.preps.push_back(pi);
    tr.last_uv = o.uv_px;
    tr.last_frame = o.frame_index;
    p.track = best;
  }

  // 3. Rays: one per track, through its mean centroid (the detections of a still marker agree to their noise, so
  // one unprojection serves them all).
  std::set<int> seeing;
  for (Track& tr : tracks) {
    std::vector<int> dets;
    for (int pi : tr.preps) dets.push_back(preps[pi].obs);
    const WitnessCamera& cam = cams[tr.cam];
    Eigen::Vector3d bearing;
    if (!Unproject(cam.intrinsics, MeanObservation(obs, dets).uv_px, &bearing).ok() || !bearing.allFinite()) {
      tr.valid = false;
      for (int pi : tr.preps) {
        e.rejected.push_back({preps[pi].obs, "outside the camera model's domain"});
        preps[pi].rejected = true;
      }
      continue;
    }
    tr.dir = (cam.T_world_cam.rotation * bearing).normalized();
    seeing.insert(tr.cam);
    // A still marker is in (nearly) every frame of its camera; a track in fewer than half is a moving marker or
    // a flickering blob.
    tr.steady = 2 * tr.preps.size() >= frames_of_cam[tr.cam].size();
    out.had_unsteady = out.had_unsteady || !tr.steady;
  }
  if (seeing.size() < 2) {
    out.camera_problem = true;
    return fail(seeing.empty() ? "rig seen by no witness camera"
                               : "rig seen by fewer than two cameras (" + CameraList(cams, seeing) + ")");
  }

  // 4a. Candidates per class: rays of steady tracks from different cameras that meet.
  const int num_classes = static_cast<int>(markers_of_class.size());
  std::vector<std::vector<Candidate>> candidates(num_classes);
  for (int cls = 0; cls < num_classes; ++cls) {
    std::vector<int> ts;
    for (int t = 0; t < static_cast<int>(tracks.size()); ++t)
      if (tracks[t].cls == cls && tracks[t].steady) ts.push_back(t);
    std::vector<Candidate> found;
    for (std::size_t a = 0; a < ts.size(); ++a) {
      for (std::size_t b = a + 1; b < ts.size(); ++b) {
        const Track &ta = tracks[ts[a]], &tb = tracks[ts[b]];
        if (ta.cam == tb.cam) continue;
        // A pair already inside a candidate grows into that candidate again (the growth takes the closest track
        // of every camera around the same point): skip it.
        bool known = false;
        for (const Candidate& c : found)
          known = known || (std::binary_search(c.tracks.begin(), c.tracks.end(), ts[a]) &&
                            std::binary_search(c.tracks.begin(), c.tracks.end(), ts[b]));
        if (known) continue;
        Eigen::Vector3d X;
        if (!IntersectRays({blocks.centre[ta.cam], blocks.centre[tb.cam]}, {ta.dir, tb.dir}, &X)) continue;
        double da, db;
        if (RayDistance(blocks.centre[ta.cam], ta.dir, X, &da) > 0.5 * kRayMeetTolerance_m || da <= 0) continue;
        if (RayDistance(blocks.centre[tb.cam], tb.dir, X, &db) > 0.5 * kRayMeetTolerance_m || db <= 0) continue;
        // Grow: the closest track of every other camera within the tolerance.
        std::vector<int> members = {ts[a], ts[b]};
        for (int pass = 0; pass < 2; ++pass) {
          std::map<int, std::pair<double, int>> best_of_cam;
          for (int t : ts) {
            double depth;
            const double d = RayDistance(blocks.centre[tracks[t].cam], tracks[t].dir, X, &depth);
            if (depth <= 0 || d > kRayMeetTolerance_m) continue;
            auto it = best_of_cam.find(tracks[t].cam);
            if (it == best_of_cam.end() || d < it->second.first) best_of_cam[tracks[t].cam] = {d, t};
          }
          members.clear();
          for (const auto& [cam, dt] : best_of_cam) members.push_back(dt.second);
          if (members.size() < 2) break;
          std::vector<Eigen::Vector3d> os, ds;
          for (int t : members) {
            os.push_back(blocks.centre[tracks[t].cam]);
            ds.push_back(tracks[t].dir);
          }
          if (!IntersectRays(os, ds, &X)) {
            members.clear();
            break;
          }
        }
        if (members.size() < 2) continue;
        std::sort(members.begin(), members.end());
        bool duplicate = false;
        for (const Candidate& c : found) duplicate = duplicate || c.tracks == members;
        if (duplicate) continue;
        Candidate c;
        c.cls = cls;
        c.tracks = members;
        c.point = X;
        double ss = 0, depth;
        for (int t : members) ss += std::pow(RayDistance(blocks.centre[tracks[t].cam], tracks[t].dir, X, &depth), 2);
        c.spread = std::sqrt(ss / members.size());
        found.push_back(c);
      }
    }
    // Drop candidates whose tracks are a subset of a bigger one's; keep the best supported.
    std::vector<Candidate> kept;
    std::sort(found.begin(), found.end(), [](const Candidate& x, const Candidate& y) {
      return x.tracks.size() != y.tracks.size() ? x.tracks.size() > y.tracks.size() : x.spread < y.spread;
    });
    for (const Candidate& c : found) {
      bool subset_of = false;
      for (const Candidate& k : kept)
        subset_of = subset_of || std::includes(k.tracks.begin(), k.tracks.end(), c.tracks.begin(), c.tracks.end());
      if (!subset_of && static_cast<int>(kept.size()) < kMaxCandidatesPerClass) kept.push_back(c);
    }
    candidates[cls] = std::move(kept);
  }

  // 4b. Assignment of candidates to markers by the rig's geometry.
  std::vector<int> choice(num_markers, -1), best_choice, best_bad_choice;
  int best_count = 0, evaluated = 0;
  double best_residual = 0, best_bad_residual = std::numeric_limits<double>::infinity();
  bool collinear_only = false;
  std::vector<double> best_bad_residuals;
  std::set<int> used_tracks;
  std::function<void(int)> search = [&](int m) {
    if (evaluated >= kMaxAssignments) return;
    if (m == num_markers) {
      std::vector<Eigen::Vector3d> src, dst;
      std::vector<int> ids;
      for (int k = 0; k < num_markers; ++k) {
        if (choice[k] < 0) continue;
        const int cls = class_of[rig.markers[k].color_class];
        src.push_back(rig.markers[k].position_rig_m);
        dst.push_back(candidates[cls][choice[k]].point);
        ids.push_back(k);
      }
      const int count = static_cast<int>(src.size());
      if (count < 3 || count < best_count) return;
      ++evaluated;
      if (LineDeviation(src) <= kCollinear_m) {
        if (best_count == 0) collinear_only = true;
        if (best_bad_choice.empty()) best_bad_choice = choice;
        return;
      }
      Rigid3d T;
      double max_r;
      std::vector<double> rs;
      if (!FitRigid(src, dst, &T, &max_r, &rs)) return;
      if (max_r > kKabschTolerance_m) {
        if (max_r < best_bad_residual) {
          best_bad_residual = max_r;
          best_bad_choice = choice;
          best_bad_residuals.assign(num_markers, 0.0);
          for (int k = 0; k < count; ++k) best_bad_residuals[ids[k]] = rs[k];
        }
        return;
      }
      if (count > best_count || max_r < best_residual) {
        best_count = count;
        best_residual = max_r;
        best_choice = choice;
        collinear_only = false;
      }
      return;
    }
    const int cls = class_of[rig.markers[m].color_class];
    for (int c = 0; c < static_cast<int>(candidates[cls].size()); ++c) {
      const Candidate& cand = candidates[cls][c];
      bool clash = false;
      for (int t : cand.tracks) clash = clash || used_tracks.count(t);
      if (clash) continue;
      choice[m] = c;
      for (int t : cand.tracks) used_tracks.insert(t);
      search(m + 1);
      for (int t : cand.tracks) used_tracks.erase(t);
      choice[m] = -1;
    }
    search(m + 1);
  };
  search(0);
  if (best_choice.empty()) {
    std::vector<std::string> found_ids;
    for (int m = 0; m < num_markers; ++m)
      if (!candidates[class_of[rig.markers[m].color_class]].empty()) found_ids.push_back(rig.markers[m].id);
    std::string list;
    for (const std::string& id : found_ids) list += (list.empty() ? "" : ", ") + id;
    if (collinear_only || (!best_bad_choice.empty() && best_bad_residuals.empty())) {
      std::string line;
      for (int m = 0; m < num_markers; ++m)
        if (best_bad_choice[m] >= 0) line += (line.empty() ? "" : ", ") + rig.markers[m].id;
      return fail(std::to_string(found_ids.size()) + " of " + std::to_string(num_markers) +
                  " markers found, need 3 not collinear: " + line + " are on one line");
    }
    if (!best_bad_residuals.empty()) {
      std::string bad;
      for (int m = 0; m < num_markers; ++m)
        if (best_bad_residuals[m] > kKabschTolerance_m) bad += (bad.empty() ? "" : ", ") + rig.markers[m].id;
      return fail("inconsistent geometry: the best assignment leaves a " + Length(best_bad_residual, "cm") +
                  " Kabsch residual (markers " + bad + ")");
    }
    return fail(std::to_string(found_ids.size()) + " of " + std::to_string(num_markers) + " markers found" +
                (list.empty() ? "" : " (" + list + ")") + " in two or more cameras, need 3");
  }

  // Ghosts, and the observations of every assigned marker.
  std::vector<int> marker_of_track(tracks.size(), -1);
  for (int m = 0; m < num_markers; ++m) {
    if (best_choice[m] < 0) continue;
    for (int t : candidates[class_of[rig.markers[m].color_class]][best_choice[m]].tracks) marker_of_track[t] = m;
  }
  std::vector<std::vector<int>> preps_of_marker(num_markers);
  for (int pi = 0; pi < static_cast<int>(preps.size()); ++pi) {
    if (preps[pi].rejected) continue;
    const int m = marker_of_track[preps[pi].track];
    if (m >= 0) {
      preps_of_marker[m].push_back(pi);
    } else {
      e.rejected.push_back({preps[pi].obs, tracks[preps[pi].track].steady ? "ghost" : "not stationary"});
      preps[pi].rejected = true;
    }
  }

  // 5. Triangulation per marker: linear on every ray, then Gauss–Newton on the reprojection error; outliers out.
  const ceres::Solver::Options solver = SmallSolverOptions();
  std::vector<Eigen::Vector3d> src, dst;
  for (int m = 0; m < num_markers; ++m) {
    if (preps_of_marker[m].empty()) continue;
    // Each round rejects the outliers of the one camera that misses the point most, then triangulates again: a
    // camera whose detections are off (a merged or occluded blob) pulls the point, and the other cameras' detections
    // would miss it with it.
    for (int round = 0; round < 8; ++round) {
      // Per camera: its detections of the marker (one track, still), their mean ray and collapsed observation.
      std::map<int, std::vector<int>> preps_of_cam;
      for (int pi : preps_of_marker[m])
        if (!preps[pi].rejected) preps_of_cam[preps[pi].cam].push_back(pi);
      std::vector<Eigen::Vector3d> os, ds;
      std::vector<std::pair<int, MarkerObservation>> collapsed;  // (camera, MeanObservation)
      for (const auto& [cam, pis] : preps_of_cam) {
        os.push_back(blocks.centre[cam]);
        ds.push_back(tracks[preps[pis.front()].track].dir);
        std::vector<int> dets;
        for (int pi : pis) dets.push_back(preps[pi].obs);
        collapsed.emplace_back(cam, MeanObservation(obs, dets));
      }
      Eigen::Vector3d X;
      if (preps_of_cam.size() < 2 || !IntersectRays(os, ds, &X)) break;
      RefinePoint(collapsed, cams, blocks.pose, &X);
      // Detections whose ray misses the marker by more than outlier_sigma σ (in the image), of the worst camera.
      std::map<int, double> miss_of_prep;
      int worst_cam = -1;
      double worst = options.outlier_sigma;
      for (const auto& [cam, pis] : preps_of_cam) {
        const auto uv = Project(cams[cam].intrinsics, cams[cam].T_world_cam.Inverse() * X);
        for (int pi : pis) {
          const MarkerObservation& o = obs[preps[pi].obs];
          const double k = uv ? (*uv - o.uv_px).norm() / o.sigma_px : std::numeric_limits<double>::infinity();
          miss_of_prep[pi] = k;
          if (k > worst) worst = k, worst_cam = cam;
        }
      }
      e.marker_world[m] = X;
      e.marker_found[m] = true;
      if (worst_cam < 0) break;
      for (int pi : preps_of_cam[worst_cam]) {
        if (miss_of_prep[pi] <= options.outlier_sigma) continue;
        char buf[48];
        std::snprintf(buf, sizeof(buf), "outlier %.1fσ", std::min(miss_of_prep[pi], 1e6));
        e.rejected.push_back({preps[pi].obs, buf});
        preps[pi].rejected = true;
      }
    }
    if (e.marker_found[m]) {
      src.push_back(rig.markers[m].position_rig_m);
      dst.push_back(e.marker_world[m]);
    }
  }
  if (src.size() < 3 || LineDeviation(src) <= kCollinear_m) {
    std::string list;
    for (int m = 0; m < num_markers; ++m)
      if (e.marker_found[m]) list += (list.empty() ? "" : ", ") + rig.markers[m].id;
    return fail(std::to_string(src.size()) + " of " + std::to_string(num_markers) + " markers found, need 3 not " +
                "collinear" + (list.empty() ? "" : ": " + list));
  }

  // 6. Kabsch, then the rig pose on every observation's reprojection error, witnesses fixed.
  Rigid3d T;
  double max_r;
  if (!FitRigid(src, dst, &T, &max_r)) return fail("the Kabsch fit of the triangulated markers failed");
  std::vector<AssignedObservation> assigned;
  for (int m = 0; m < num_markers; ++m)
    for (int pi : preps_of_marker[m])
      if (!preps[pi].rejected) assigned.push_back({preps[pi].obs, m});
  solve::PoseBlock rig_block = solve::ToPoseBlock(T);
  for (int round = 0; round < 3; ++round) {
    // The detections of one (camera, marker) collapsed to one observation (MeanObservation).
    std::map<std::pair<int, int>, std::vector<int>> detections;
    for (const AssignedObservation& a : assigned)
      detections[{obs[a.observation].camera, a.marker}].push_back(a.observation);
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    static solve::PoseManifold manifold;  // stateless; Ceres only calls its const methods
    for (const auto& [key, dets] : detections) {
      problem.AddResidualBlock(PoseCost(MeanObservation(obs, dets), rig.markers[key.second].position_rig_m,
                                        cams[key.first], blocks.pose[key.first]),
                               CollapsedHuber(kHuberSigma, dets.size()), rig_block.data());
    }
    problem.SetManifold(rig_block.data(), &manifold);
    ceres::Solver::Summary summary;
    const solve::PoseBlock start = rig_block;
    ceres::Solve(solver, &problem, &summary);
    if (!summary.IsSolutionUsable() ||
        !std::all_of(rig_block.begin(), rig_block.end(), [](double v) { return std::isfinite(v); })) {
      rig_block = start;
      if (round == 0) return fail("the rig pose refinement failed: " + summary.message);
    }
    // Outliers against the refined pose: each detection against its marker's one projection per camera.
    const Rigid3d T_ref = solve::FromPoseBlock(rig_block);
    std::map<std::pair<int, int>, std::optional<Eigen::Vector2d>> projected;
    for (const auto& [key, dets] : detections) {
      const auto uv = Project(cams[key.first].intrinsics,
                              cams[key.first].T_world_cam.Inverse() * (T_ref * rig.markers[key.second].position_rig_m));
      projected[key] = uv ? std::optional<Eigen::Vector2d>(*uv) : std::nullopt;
    }
    std::vector<AssignedObservation> kept;
    for (const AssignedObservation& a : assigned) {
      const MarkerObservation& o = obs[a.observation];
      const std::optional<Eigen::Vector2d>& uv = projected[{o.camera, a.marker}];
      const double k = uv ? (*uv - o.uv_px).norm() / o.sigma_px : std::numeric_limits<double>::infinity();
      if (k > options.outlier_sigma) {
        char buf[48];
        std::snprintf(buf, sizeof(buf), "outlier %.1fσ", std::min(k, 1e6));
        e.rejected.push_back({a.observation, buf});
      } else {
        kept.push_back(a);
      }
    }
    const bool changed = kept.size() != assigned.size();
    assigned = std::move(kept);
    if (!changed) break;
  }
  T = solve::FromPoseBlock(rig_block);

  // Residuals, RMS, and the covariance: H⁻¹ of the whitened problem plus the witnesses' propagated covariance.
  Mat6 H = Mat6::Zero();
  std::vector<Eigen::MatrixXd> B(cams.size());  // per camera: Σ J_rigᵀ [J_cam J_K]
  double ss = 0;
  std::set<int> cams_used;
  std::set<std::pair<int, uint64_t>> frames_used;
  // The Jacobians depend on the projected marker, not on the measured centroid: one linearisation per (camera,
  // marker) for σ = 1, weighted by Σ 1/σᵢ² of its detections, serves them all.
  std::map<std::pair<int, int>, MarkerLinearisation> groups;
  for (const AssignedObservation& a : assigned) {
    const MarkerObservation& o = obs[a.observation];
    auto [it, fresh] = groups.try_emplace({o.camera, a.marker});
    MarkerLinearisation& g = it->second;
    if (fresh) {
      g.ok =
          Linearise(o, rig.markers[a.marker].position_rig_m, cams[o.camera], blocks.pose[o.camera], rig_block, &g.unit);
      if (g.ok) {
        g.unit.r = g.unit.r * o.sigma_px + o.uv_px;
        g.unit.J_rig *= o.sigma_px;
        g.unit.J_cam *= o.sigma_px;
        g.unit.J_K *= o.sigma_px;
      }
    }
    if (!g.ok) {
      e.rejected.push_back({a.observation, "outside the camera model's domain at the rig pose"});
      continue;
    }
    g.weight += 1.0 / (o.sigma_px * o.sigma_px);
    const Eigen::Vector2d r_px = g.unit.r - o.uv_px;
    ss += r_px.squaredNorm();
    e.used.push_back(a);
    e.residual_px.push_back(r_px);
    cams_used.insert(o.camera);
    frames_used.insert({o.camera, o.frame_index});
  }
  for (const auto& [key, g] : groups) {
    if (!g.ok) continue;
    const int cam = key.first;
    H += g.weight * g.unit.J_rig.transpose() * g.unit.J_rig;
    const int nk = static_cast<int>(g.unit.J_K.cols());
    Eigen::MatrixXd Jc(2, 6 + nk);
    Jc << g.unit.J_cam, g.unit.J_K;
    if (B[cam].size() == 0) B[cam] = Eigen::MatrixXd::Zero(6, 6 + nk);
    B[cam] += g.weight * g.unit.J_rig.transpose() * Jc;
  }
  if (cams_used.size() < 2) return fail("rig seen by fewer than two cameras (" + CameraList(cams, cams_used) + ")");
  Eigen::SelfAdjointEigenSolver<Mat6> es(H);
  if (!(es.eigenvalues()(0) > 1e-12 * std::max(1.0, es.eigenvalues()(5))))
    return fail("the rig pose is not constrained by the observations (singular normal matrix)");
  const Mat6 H_inv = H.inverse();
  std::vector<Eigen::MatrixXd> G(cams.size());  // ∂x̂/∂θ_c = −H⁻¹ B_c (the sign drops out of the covariance)
  for (std::size_t c = 0; c < cams.size(); ++c)
    if (B[c].size() != 0) G[c] = H_inv * B[c];
  Mat6 cov = H_inv;
  if (const Eigen::MatrixXd P = PropagateWitnessCovariance(cams, G); P.rows() == 6) cov += P;
  cov = 0.5 * (cov + cov.transpose());
  if (!Finite(cov)) return fail("the rig pose covariance is not finite");

  e.ok = true;
  e.T_world_rig = T;
  e.covariance = cov;
  e.rms_px = e.used.empty() ? 0.0 : std::sqrt(ss / e.used.size());
  e.cameras.assign(cams_used.begin(), cams_used.end());
  e.frames = static_cast<int>(frames_used.size());
  for (int m = 0; m < num_markers; ++m)
    if (!e.marker_found[m]) e.marker_world[m] = T * rig.markers[m].position_rig_m;
  out.measurement_covariance = H_inv;

  // 3 (continued). Motion: the pose on the first half of the window's frames against the second half.
  if (check_motion) {
    int64_t t_lo = std::numeric_limits<int64_t>::max(), t_hi = std::numeric_limits<int64_t>::min();
    for (const AssignedObservation& a : e.used) {
      t_lo = std::min(t_lo, obs[a.observation].capture_timestamp_ns);
      t_hi = std::max(t_hi, obs[a.observation].capture_timestamp_ns);
    }
    const double mid = 0.5 * (static_cast<double>(t_lo) + static_cast<double>(t_hi));
    std::vector<AssignedObservation> first, second;
    for (const AssignedObservation& a : e.used) {
      const double t = static_cast<double>(obs[a.observation].capture_timestamp_ns);
      if (t < mid) first.push_back(a);
      if (t > mid) second.push_back(a);
    }
    Rigid3d T1 = T, T2 = T;
    Mat6 C1, C2;
    if (!first.empty() && !second.empty() && RefineOnSubset(groups, obs, first, &T1, &C1) &&
        RefineOnSubset(groups, obs, second, &T2, &C2)) {
      double s2 = 0;
      for (const RigMarker& m : rig.markers) s2 += (T1 * m.position_rig_m - T2 * m.position_rig_m).squaredNorm();
      e.motion_m = std::sqrt(s2 / rig.markers.size());
      const Vec6 d = MinusPose(T2, T1);
      const double chi2 = d.dot((C1 + C2).ldlt().solve(d));
      if (e.motion_m > options.max_motion_m && chi2 > kMotionChi2) {
        const double motion = e.motion_m;
        fail(MovedProblem(motion, options));
        e.motion_m = motion;
        return out;
      }
    }
  }
  return out;
}

}  // namespace

bool RegistrationOptions::Check(std::string* why) const {
  auto bad = [&](const char* field) {
    if (why) *why = std::string(field) + " must be finite and > 0";
    return false;
  };
  if (!(window_s > 0) || !std::isfinite(window_s)) return bad("window_s");
  if (!(max_motion_m > 0) || !std::isfinite(max_motion_m)) return bad("max_motion_m");
  if (!(outlier_sigma > 0) || !std::isfinite(outlier_sigma)) return bad("outlier_sigma");
  if (!(default_sigma_px > 0) || !std::isfinite(default_sigma_px)) return bad("default_sigma_px");
  return true;
}

namespace {

// Steps 1–6 with every observation taken as the projection of its marker's centre.
RigPoseEstimate EstimateOnCentres(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                  const std::vector<MarkerObservation>& obs, const RegistrationOptions& options) {
  RigPoseEstimate failed;
  failed.marker_world.assign(rig.markers.size(), Eigen::Vector3d::Zero());
  failed.marker_found.assign(rig.markers.size(), false);
  std::string why;
  if (!options.Check(&why)) {
    failed.problem = "registration options: " + why;
    return failed;
  }
  if (rig.markers.size() < 3) {
    failed.problem = "the rig has fewer than 3 markers";
    return failed;
  }
  CameraBlocks blocks;
  for (const WitnessCamera& c : cams) {
    std::string bad;
    if (!ValidateIntrinsics(c.intrinsics, &bad) || !IsValidPose(c.T_world_cam, &bad) || !c.pose_sigma.allFinite()) {
      failed.problem = "witness camera " + c.id + ": " + (bad.empty() ? "pose_sigma is not finite" : bad);
      return failed;
    }
    blocks.pose.push_back(solve::ToPoseBlock(c.T_world_cam));
    blocks.centre.push_back(c.T_world_cam.translation);
  }
  // Observations in time order (the tracks link consecutive frames); bad camera indices out.
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(obs.size()); ++i) {
    if (obs[i].camera < 0 || obs[i].camera >= static_cast<int>(cams.size())) {
      failed.rejected.push_back({i, "camera index out of range"});
      continue;
    }
    order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return obs[a].capture_timestamp_ns < obs[b].capture_timestamp_ns; });
  CoreResult main = Core(rig, cams, blocks, obs, order, options, /*check_motion=*/true);
  for (const auto& r : failed.rejected) main.estimate.rejected.push_back(r);

  // Step 6 per frame when needed: a window with tracks that do not persist, or one that failed, gets the pose of
  // every frame that can be registered on its own; one that differs significantly from the window's pose (or, when
  // that failed, from the first usable frame's) by more than the limit is a moving rig.
  const bool moved_already = main.estimate.problem.rfind("the rig moved", 0) == 0;
  if (!moved_already && !main.camera_problem && (main.had_unsteady || !main.estimate.ok) && order.size() > 1) {
    // A frame: the observations within a few ms of its first one (the witnesses' clocks agree to well under that,
    // and frames are ≥ 1/60 s apart).
    constexpr int64_t kFrameSpan_ns = 5'000'000;
    std::vector<std::vector<int>> epochs;
    int64_t epoch_start = 0;
    for (int i : order) {
      if (epochs.empty() || obs[i].capture_timestamp_ns > epoch_start + kFrameSpan_ns) {
        epochs.emplace_back();
        epoch_start = obs[i].capture_timestamp_ns;
      }
      epochs.back().push_back(i);
    }
    bool have_ref = main.estimate.ok;
    Rigid3d ref = main.estimate.T_world_rig;
    Mat6 ref_cov = main.measurement_covariance;
    double worst = 0;
    bool moved = false;
    for (std::size_t k = 0; epochs.size() > 1 && k < epochs.size(); ++k) {
      const CoreResult f = Core(rig, cams, blocks, obs, epochs[k], options, false);
      if (!f.estimate.ok) continue;
      if (!have_ref) {
        have_ref = true;
        ref = f.estimate.T_world_rig;
        ref_cov = f.measurement_covariance;
        continue;
      }
      double s2 = 0;
      for (const RigMarker& m : rig.markers)
        s2 += (ref * m.position_rig_m - f.estimate.T_world_rig * m.position_rig_m).squaredNorm();
      const double motion = std::sqrt(s2 / rig.markers.size());
      const Vec6 d = MinusPose(f.estimate.T_world_rig, ref);
      const double chi2 = d.dot((ref_cov + f.measurement_covariance).ldlt().solve(d));
      if (chi2 > kMotionChi2) {
        worst = std::max(worst, motion);
        moved = moved || motion > options.max_motion_m;
      }
    }
    if (moved) {
      RigPoseEstimate m = failed;
      m.problem = MovedProblem(worst, options);
      m.motion_m = worst;
      return m;
    }
  }
  return main.estimate;
}

}  // namespace

RigPoseEstimate EstimateRigPose(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                const std::vector<MarkerObservation>& obs, const RegistrationOptions& options) {
  RigPoseEstimate e = EstimateOnCentres(rig, cams, obs, options);
  e.sphere_offset_px.assign(e.used.size(), Eigen::Vector2d::Zero());
  // The sphere model: the offsets at the first pose are off by a fraction of themselves (the pose moved by them);
  // the second pass takes the remainder to second order, like CorrectCircleCentroids.
  for (int pass = 0; pass < 2 && e.ok && options.sphere_model; ++pass) {
    std::vector<Eigen::Vector2d> offset_of_obs;
    const std::vector<MarkerObservation> corrected = CorrectSphereCentroids(rig, cams, obs, e, &offset_of_obs);
    RigPoseEstimate next = EstimateOnCentres(rig, cams, corrected, options);
    if (!next.ok) break;  // keep the pose of the centres (a failure here would be the model's, not the data's)
    next.sphere_offset_px.clear();
    for (const AssignedObservation& a : next.used) {
      next.sphere_offset_px.push_back(offset_of_obs[static_cast<std::size_t>(a.observation)]);
    }
    e = std::move(next);
  }
  return e;
}

}  // namespace lightcap::reg
