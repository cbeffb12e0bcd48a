// Registration's motion checks (docs/registration.md "Method" 3, "Implementation notes: Motion"): the window's pose
// on its first half of frames against its second half, and for windows with unsteady tracks or that failed, each
// frame registered on its own against the window's (or the first usable frame's) pose. A move fails the capture
// only when it is above the limit and significant under the poses' measurement covariances.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

#include "host/register/rig_stages.h"

namespace lightcap::reg {
namespace {

// A motion between two poses is "significant" when the pose difference's χ²(6) under their measurement
// covariances exceeds this (p ≈ 3e-5), so noise alone never fails a capture.
constexpr double kMotionChi2 = 30.0;
// A frame: the observations within a few ms of its first one (the witnesses' clocks agree to well under that, and
// frames are ≥ 1/60 s apart).
constexpr int64_t kFrameSpan_ns = 5'000'000;

// RMS over the rig's markers of their displacement between the rig poses T1 and T2 (metres).
double MarkerMotion(const Rig& rig, const Rigid3d& T1, const Rigid3d& T2) {
  double s2 = 0;
  for (const RigMarker& m : rig.markers) s2 += (T1 * m.position_rig_m - T2 * m.position_rig_m).squaredNorm();
  return std::sqrt(s2 / rig.markers.size());
}

}  // namespace

std::string MovedProblem(double motion_m, const RegistrationOptions& options) {
  return "the rig moved " + Length(motion_m, "mm") + " during the capture window (limit " +
         Length(options.max_motion_m, "mm") + ")";
}

bool MovedOverWindow(const Rig& rig, const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                     const PoseSolution& solution, RigPoseEstimate* e) {
  int64_t t_lo = std::numeric_limits<int64_t>::max(), t_hi = std::numeric_limits<int64_t>::min();
  for (const AssignedObservation& a : e->used) {
    t_lo = std::min(t_lo, obs[a.observation].capture_timestamp_ns);
    t_hi = std::max(t_hi, obs[a.observation].capture_timestamp_ns);
  }
  const double mid = 0.5 * (static_cast<double>(t_lo) + static_cast<double>(t_hi));
  std::vector<AssignedObservation> first, second;
  for (const AssignedObservation& a : e->used) {
    const double t = static_cast<double>(obs[a.observation].capture_timestamp_ns);
    if (t < mid) first.push_back(a);
    if (t > mid) second.push_back(a);
  }
  Rigid3d T1 = e->T_world_rig, T2 = e->T_world_rig;
  Mat6 C1, C2;
  if (first.empty() || second.empty() || !RefineOnSubset(solution.groups, obs, first, &T1, &C1) ||
      !RefineOnSubset(solution.groups, obs, second, &T2, &C2)) {
    return false;
  }
  e->motion_m = MarkerMotion(rig, T1, T2);
  const Vec6 d = MinusPose(T2, T1);
  const double chi2 = d.dot((C1 + C2).ldlt().solve(d));
  return e->motion_m > options.max_motion_m && chi2 > kMotionChi2;
}

double MovedBetweenFrames(const Rig& rig, const std::vector<MarkerObservation>& obs, const std::vector<int>& order,
                          const RegistrationOptions& options, const CoreResult& window,
                          const std::function<CoreResult(const std::vector<int>&)>& core) {
  std::vector<std::vector<int>> epochs;
  int64_t epoch_start = 0;
  for (int i : order) {
    if (epochs.empty() || obs[i].capture_timestamp_ns > epoch_start + kFrameSpan_ns) {
      epochs.emplace_back();
      epoch_start = obs[i].capture_timestamp_ns;
    }
    epochs.back().push_back(i);
  }
  bool have_ref = window.estimate.ok;
  Rigid3d ref = window.estimate.T_world_rig;
  Mat6 ref_cov = window.measurement_covariance;
  double worst = 0;
  bool moved = false;
  for (std::size_t k = 0; epochs.size() > 1 && k < epochs.size(); ++k) {
    const CoreResult f = core(epochs[k]);
    if (!f.estimate.ok) continue;
    if (!have_ref) {
      have_ref = true;
      ref = f.estimate.T_world_rig;
      ref_cov = f.measurement_covariance;
      continue;
    }
    const double motion = MarkerMotion(rig, ref, f.estimate.T_world_rig);
    const Vec6 d = MinusPose(f.estimate.T_world_rig, ref);
    const double chi2 = d.dot((ref_cov + f.measurement_covariance).ldlt().solve(d));
    if (chi2 > kMotionChi2) {
      worst = std::max(worst, motion);
      moved = moved || motion > options.max_motion_m;
    }
  }
  return moved ? worst : -1.0;
}

}  // namespace lightcap::reg
