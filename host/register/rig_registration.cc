// Probe registration, EstimateRigPose (docs/registration.md "Method"): validates the inputs, runs the stages of
// rig_stages.h on the window (association → triangulation → pose → motion checks) and the sphere model's passes.
#include "host/register/rig_registration.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "host/register/rig_stages.h"
#include "host/register/sphere_centroid.h"
#include "host/solve/pose_manifold.h"

namespace lightcap::reg {
namespace {

// *out as a failure with `problem`: no pose, no used observations, no markers (the rejections kept).
CoreResult& Fail(CoreResult& out, int num_markers, const std::string& problem) {
  RigPoseEstimate& e = out.estimate;
  e.ok = false;
  e.problem = problem;
  e.used.clear();
  e.residual_px.clear();
  e.T_world_rig = Rigid3d();
  e.covariance.setZero();
  for (auto& p : e.marker_world) p.setZero();
  e.marker_found.assign(num_markers, false);
  return out;
}

// Steps 5–6 and the window's motion check on an association of obs (whose rejections it starts from).
CoreResult SolveAssociated(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                           const std::vector<MarkerObservation>& obs, const RegistrationOptions& options, Association a,
                           bool check_motion) {
  CoreResult out;
  RigPoseEstimate& e = out.estimate;
  const int num_markers = static_cast<int>(rig.markers.size());
  e.marker_world.assign(num_markers, Eigen::Vector3d::Zero());
  e.marker_found.assign(num_markers, false);
  e.rejected = a.rejected;
  out.had_unsteady = a.had_unsteady;
  out.camera_problem = a.camera_problem;
  if (!a.problem.empty()) return Fail(out, num_markers, a.problem);
  if (std::string p = TriangulateMarkers(rig, cams, blocks, obs, options, &a, &e); !p.empty())
    return Fail(out, num_markers, p);
  PoseSolution solution;
  if (std::string p = SolveRigPose(rig, cams, blocks, obs, options, a, &e, &solution); !p.empty())
    return Fail(out, num_markers, p);
  out.measurement_covariance = solution.measurement_covariance;
  if (check_motion && MovedOverWindow(rig, obs, options, solution, &e)) {
    const double motion = e.motion_m;
    Fail(out, num_markers, MovedProblem(motion, options));
    e.motion_m = motion;
  }
  return out;
}

// Steps 1–6 on obs[subset]; *association (if not null): the association they used.
CoreResult Core(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                const std::vector<MarkerObservation>& obs, const std::vector<int>& subset,
                const RegistrationOptions& options, bool check_motion, Association* association = nullptr) {
  Association a = Associate(rig, cams, blocks, obs, subset);
  if (association != nullptr) *association = a;
  return SolveAssociated(rig, cams, blocks, obs, options, std::move(a), check_motion);
}

// What every pass over one window shares: the witnesses' blocks, the observations in time order, and the failure
// that starts from the observations rejected before any step (bad camera indices).
struct Window {
  bool ok = false;
  RigPoseEstimate failed;
  CameraBlocks blocks;
  std::vector<int> order;
};

Window PrepareWindow(const Rig& rig, const std::vector<WitnessCamera>& cams, const std::vector<MarkerObservation>& obs,
                     const RegistrationOptions& options) {
  Window w;
  w.failed.marker_world.assign(rig.markers.size(), Eigen::Vector3d::Zero());
  w.failed.marker_found.assign(rig.markers.size(), false);
  std::string why;
  if (!options.Check(&why)) {
    w.failed.problem = "registration options: " + why;
    return w;
  }
  if (rig.markers.size() < 3) {
    w.failed.problem = "the rig has fewer than 3 markers";
    return w;
  }
  for (const WitnessCamera& c : cams) {
    std::string bad;
    if (!ValidateIntrinsics(c.intrinsics, &bad) || !IsValidPose(c.T_world_cam, &bad) || !c.pose_sigma.allFinite()) {
      w.failed.problem = "witness camera " + c.id + ": " + (bad.empty() ? "pose_sigma is not finite" : bad);
      return w;
    }
    w.blocks.pose.push_back(solve::ToPoseBlock(c.T_world_cam));
    w.blocks.centre.push_back(c.T_world_cam.translation);
  }
  // Observations in time order (the tracks link consecutive frames); bad camera indices out.
  for (int i = 0; i < static_cast<int>(obs.size()); ++i) {
    if (obs[i].camera < 0 || obs[i].camera >= static_cast<int>(cams.size())) {
      w.failed.rejected.push_back({i, "camera index out of range"});
      continue;
    }
    w.order.push_back(i);
  }
  std::stable_sort(w.order.begin(), w.order.end(),
                   [&](int a, int b) { return obs[a].capture_timestamp_ns < obs[b].capture_timestamp_ns; });
  w.ok = true;
  return w;
}

// Steps 1–6 with every observation taken as the projection of its marker's centre; *association: the window's
// (steps 1–4 on all of its observations).
RigPoseEstimate EstimateOnCentres(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                  const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                                  const Window& w, Association* association) {
  CoreResult main = Core(rig, cams, w.blocks, obs, w.order, options, /*check_motion=*/true, association);
  for (const auto& r : w.failed.rejected) main.estimate.rejected.push_back(r);
  // Step 6 per frame when needed: a window with tracks that do not persist, or one that failed, gets the pose of
  // every frame that can be registered on its own.
  const bool moved_already = main.estimate.problem.rfind("the rig moved", 0) == 0;
  if (!moved_already && !main.camera_problem && (main.had_unsteady || !main.estimate.ok) && w.order.size() > 1) {
    const double moved = MovedBetweenFrames(rig, obs, w.order, options, main, [&](const std::vector<int>& frame) {
      return Core(rig, cams, w.blocks, obs, frame, options, false);
    });
    if (moved >= 0) {
      RigPoseEstimate m = w.failed;
      m.problem = MovedProblem(moved, options);
      m.motion_m = moved;
      return m;
    }
  }
  return main.estimate;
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

RigPoseEstimate EstimateRigPose(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                const std::vector<MarkerObservation>& obs, const RegistrationOptions& options) {
  const Window w = PrepareWindow(rig, cams, obs, options);
  if (!w.ok) return w.failed;
  Association association;
  RigPoseEstimate e = EstimateOnCentres(rig, cams, obs, options, w, &association);
  e.sphere_offset_px.assign(e.used.size(), Eigen::Vector2d::Zero());
  // The sphere model: the offsets at the first pose are off by a fraction of themselves (the pose moved by them);
  // the second pass takes the remainder to second order, like CorrectCircleCentroids. A sub-pixel δ leaves the
  // association (steps 1–4) and the per-frame motion check as they were: each pass repeats steps 5–6 and the
  // window's motion check on the corrected observations, the rays through their means.
  for (int pass = 0; pass < 2 && e.ok && options.sphere_model; ++pass) {
    std::vector<Eigen::Vector2d> offset_of_obs;
    const std::vector<MarkerObservation> corrected = CorrectSphereCentroids(rig, cams, obs, e, &offset_of_obs);
    Association kept = association;
    RefreshTrackRays(cams, corrected, &kept);
    RigPoseEstimate next =
        SolveAssociated(rig, cams, w.blocks, corrected, options, std::move(kept), /*check_motion=*/true).estimate;
    for (const auto& r : w.failed.rejected) next.rejected.push_back(r);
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
