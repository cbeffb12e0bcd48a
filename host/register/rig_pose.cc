// Registration step 6 (docs/registration.md "Method"): the rig pose from the triangulated markers (Kabsch), refined
// on every assigned observation's reprojection error with the witnesses fixed (Ceres, pose manifold, collapsed
// Huber), outliers against the refined pose out; then the residuals and the covariance: H⁻¹ of the whitened problem
// plus the witnesses' propagated covariance.
#include <ceres/ceres.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>

#include "host/register/rig_costs.h"
#include "host/register/rig_geometry.h"
#include "host/register/rig_stages.h"
#include "host/solve/solver_options.h"

namespace lightcap::reg {
namespace {

// Huber scale of the pose refinement, in σ of the whitened 2-D residual.
constexpr double kHuberSigma = 3.0;

// 3 or 6 parameters: the normal equations are tiny. Converged when a step changes the pose by < 1e-9 relative
// (≈ 3 nm at 3 m, ≪ its σ) or the cost by < 1e-10.
ceres::Solver::Options SmallSolverOptions() {
  return solve::DenseSolverOptions(ceres::DENSE_NORMAL_CHOLESKY, 30, {1e-10, 1e-12, 1e-9});
}

// The rejections of one refinement round: each observation against its marker's projection at T (one per camera).
std::vector<AssignedObservation> KeepInliers(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                             const std::vector<MarkerObservation>& obs,
                                             const RegistrationOptions& options,
                                             const std::map<std::pair<int, int>, std::vector<int>>& detections,
                                             const Rigid3d& T, const std::vector<AssignedObservation>& assigned,
                                             RigPoseEstimate* e) {
  std::map<std::pair<int, int>, std::optional<Eigen::Vector2d>> projected;
  for (const auto& [key, dets] : detections) {
    const auto uv = Project(cams[key.first].intrinsics,
                            cams[key.first].T_world_cam.Inverse() * (T * rig.markers[key.second].position_rig_m));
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
      e->rejected.push_back({a.observation, buf});
    } else {
      kept.push_back(a);
    }
  }
  return kept;
}

// The rig pose on the assigned observations from *rig_block (Kabsch), up to 3 rounds of refinement and outlier
// rejection; *assigned keeps the inliers. Returns the problem when the first refinement fails, else "".
std::string RefinePose(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                       const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                       std::vector<AssignedObservation>* assigned, solve::PoseBlock* rig_block, RigPoseEstimate* e) {
  const ceres::Solver::Options solver = SmallSolverOptions();
  for (int round = 0; round < 3; ++round) {
    // The detections of one (camera, marker) collapsed to one observation (MeanObservation).
    std::map<std::pair<int, int>, std::vector<int>> detections;
    for (const AssignedObservation& a : *assigned)
      detections[{obs[a.observation].camera, a.marker}].push_back(a.observation);
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    static solve::PoseManifold manifold;  // stateless; Ceres only calls its const methods
    for (const auto& [key, dets] : detections) {
      problem.AddResidualBlock(PoseCost(MeanObservation(obs, dets), rig.markers[key.second].position_rig_m,
                                        cams[key.first], blocks.pose[key.first]),
                               CollapsedHuber(kHuberSigma, dets.size()), rig_block->data());
    }
    problem.SetManifold(rig_block->data(), &manifold);
    ceres::Solver::Summary summary;
    const solve::PoseBlock start = *rig_block;
    ceres::Solve(solver, &problem, &summary);
    if (!summary.IsSolutionUsable() ||
        !std::all_of(rig_block->begin(), rig_block->end(), [](double v) { return std::isfinite(v); })) {
      *rig_block = start;
      if (round == 0) return "the rig pose refinement failed: " + summary.message;
    }
    std::vector<AssignedObservation> kept =
        KeepInliers(rig, cams, obs, options, detections, solve::FromPoseBlock(*rig_block), *assigned, e);
    const bool changed = kept.size() != assigned->size();
    *assigned = std::move(kept);
    if (!changed) break;
  }
  return "";
}

// Residuals, RMS and the covariance at rig_block: H⁻¹ of the whitened problem plus the witnesses' propagated
// covariance. Fills *e's used, residual_px, covariance, rms_px, cameras, frames; returns the problem, else "".
std::string PoseCovariance(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                           const std::vector<MarkerObservation>& obs, const std::vector<AssignedObservation>& assigned,
                           const solve::PoseBlock& rig_block, RigPoseEstimate* e, PoseSolution* solution) {
  Mat6 H = Mat6::Zero();
  std::vector<Eigen::MatrixXd> B(cams.size());  // per camera: Σ J_rigᵀ [J_cam J_K]
  double ss = 0;
  std::set<int> cams_used;
  std::set<std::pair<int, uint64_t>> frames_used;
  // The Jacobians depend on the projected marker, not on the measured centroid: one linearisation per (camera,
  // marker) for σ = 1, weighted by Σ 1/σᵢ² of its detections, serves them all.
  std::map<std::pair<int, int>, MarkerLinearisation>& groups = solution->groups;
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
      e->rejected.push_back({a.observation, "outside the camera model's domain at the rig pose"});
      continue;
    }
    g.weight += 1.0 / (o.sigma_px * o.sigma_px);
    const Eigen::Vector2d r_px = g.unit.r - o.uv_px;
    ss += r_px.squaredNorm();
    e->used.push_back(a);
    e->residual_px.push_back(r_px);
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
  if (cams_used.size() < 2) {
    std::string list;
    for (int c : cams_used) list += (list.empty() ? "" : ", ") + cams[c].id;
    return "rig seen by fewer than two cameras (" + list + ")";
  }
  Eigen::SelfAdjointEigenSolver<Mat6> es(H);
  if (!(es.eigenvalues()(0) > 1e-12 * std::max(1.0, es.eigenvalues()(5))))
    return "the rig pose is not constrained by the observations (singular normal matrix)";
  const Mat6 H_inv = H.inverse();
  std::vector<Eigen::MatrixXd> G(cams.size());  // ∂x̂/∂θ_c = −H⁻¹ B_c (the sign drops out of the covariance)
  for (std::size_t c = 0; c < cams.size(); ++c)
    if (B[c].size() != 0) G[c] = H_inv * B[c];
  Mat6 cov = H_inv;
  if (const Eigen::MatrixXd P = PropagateWitnessCovariance(cams, G); P.rows() == 6) cov += P;
  cov = 0.5 * (cov + cov.transpose());
  if (!cov.allFinite()) return "the rig pose covariance is not finite";
  e->covariance = cov;
  e->rms_px = e->used.empty() ? 0.0 : std::sqrt(ss / e->used.size());
  e->cameras.assign(cams_used.begin(), cams_used.end());
  e->frames = static_cast<int>(frames_used.size());
  solution->measurement_covariance = H_inv;
  return "";
}

}  // namespace

std::string SolveRigPose(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                         const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                         const Association& a, RigPoseEstimate* e, PoseSolution* solution) {
  const int num_markers = static_cast<int>(rig.markers.size());
  std::vector<Eigen::Vector3d> src, dst;
  for (int m = 0; m < num_markers; ++m) {
    if (!e->marker_found[m]) continue;
    src.push_back(rig.markers[m].position_rig_m);
    dst.push_back(e->marker_world[m]);
  }
  Rigid3d T;
  double max_r;
  if (!FitRigid(src, dst, &T, &max_r)) return "the Kabsch fit of the triangulated markers failed";
  std::vector<AssignedObservation> assigned;
  for (int m = 0; m < num_markers; ++m)
    for (int pi : a.preps_of_marker[m])
      if (!a.preps[pi].rejected) assigned.push_back({a.preps[pi].obs, m});
  solve::PoseBlock rig_block = solve::ToPoseBlock(T);
  if (std::string problem = RefinePose(rig, cams, blocks, obs, options, &assigned, &rig_block, e); !problem.empty())
    return problem;
  T = solve::FromPoseBlock(rig_block);
  if (std::string problem = PoseCovariance(rig, cams, blocks, obs, assigned, rig_block, e, solution); !problem.empty())
    return problem;
  e->ok = true;
  e->T_world_rig = T;
  for (int m = 0; m < num_markers; ++m)
    if (!e->marker_found[m]) e->marker_world[m] = T * rig.markers[m].position_rig_m;
  return "";
}

}  // namespace lightcap::reg
