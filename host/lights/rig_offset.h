// The rig offset T_rig_cam from the lights (issue 18 item 2, docs/lights.md "Rig offset"): one 6-DOF increment
// shared by every probe, estimated jointly with the lights' positions from the blob rays, the registered rig poses
// (with their covariance) and a prior (hand_eye.yaml's result or studio.yaml's nominal value with its σ).
//
// Increment δ = (ω, υ): T_rig_cam = (R̂·Exp(ω), t̂ + υ), ω in the probe camera frame (rad), υ in the rig frame (m),
// hand_eye.yaml's convention. The probe camera pose of a capture is T_world_rig · T_rig_cam.
//
//   const RigViews rv = SplitRigViews(views, prior);               // rig-only covariance of every view
//   const RigOffsetResult r = RefineRigOffset(rays_of(rv), rv, lights_members, prior, {});
//   if (r.refined) views = ComposeViews(rv, r.T_rig_cam, r.covariance);
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "common/geometry/rigid3.h"
#include "host/lights/probe_rays.h"

namespace lightcap::lights {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// The prior of T_rig_cam: the value registration composed the probe poses with, its covariance as the prior of the
// refinement (order ω, υ), and the covariance registration composed into every probe pose (probe_poses.yaml's
// covariance holds it: hand_eye.yaml's, studio.yaml's T_rig_cam_sigma, or zero when studio.yaml states none).
struct RigOffsetPrior {
  Rigid3d T_rig_cam;
  Matrix6d covariance = Matrix6d::Zero();  // positive definite (DefaultRigOffsetCovariance when none is stated)
  Matrix6d composed_covariance = Matrix6d::Zero();
  std::string source;  // "hand_eye" | "studio" | "studio, default sigma"
};

// The prior σ of a nominal T_rig_cam whose σ is not stated (studio.yaml without rig.T_rig_cam_sigma): 5° about
// every axis and 50 mm along every axis, a tape measure's and an eye's (docs/lights.md "Rig offset").
Matrix6d DefaultRigOffsetCovariance();

// The probe views split into the rig pose and the offset: `rig_only` holds each view's T_world_cam with the
// covariance of the rig pose alone (the prior's share, J_c·Σ_prior·J_cᵀ, taken out of probe_poses.yaml's), the
// covariance every probe's rays get in the joint problem (the offset is its own parameter there).
struct RigViews {
  std::vector<ProbeView> rig_only;
  std::vector<Rigid3d> T_world_rig;
  RigOffsetPrior prior;
};

// InputError when a view has no T_world_rig, or T_world_cam is not T_world_rig · prior.T_rig_cam within 1e-6 (the
// poses were registered with another T_rig_cam: "probe 12: T_world_cam is not T_world_rig · T_rig_cam ...").
RigViews SplitRigViews(const std::vector<ProbeView>& views, const RigOffsetPrior& prior);

// The views with T_rig_cam and its covariance (as registration composes them, rig_registration.h).
std::vector<ProbeView> ComposeViews(const RigViews& rv, const Rigid3d& T_rig_cam, const Matrix6d& covariance);

struct RigOffsetOptions {
  // Observable when the lights alone (the marginal information I, no prior) determine the offset along its
  // least-constrained direction to a tenth of the default nominal σ (0.5°, 5 mm): λmin(Lᵀ·I·L) ≥ 100 with
  // L·Lᵀ = DefaultRigOffsetCovariance(). A fixed scale, not the prior's: a good hand-eye prior is combined with
  // the lights, never a reason to refuse.
  double min_information_ratio = 100.0;
  int min_lights = 2;  // lights (each seen by ≥ 3 probes) the joint problem needs
};

struct RigOffsetResult {
  bool refined = false;                    // false: the prior is kept (`reason` says why)
  std::string reason;                      // one line when !refined
  Rigid3d T_rig_cam;                       // refined, or the prior's
  Matrix6d covariance = Matrix6d::Zero();  // posterior (or the prior's when !refined)
  Eigen::Matrix<double, 6, 1> increment = Eigen::Matrix<double, 6, 1>::Zero();  // δ from the prior (ω rad, υ m)
  // Observability: the lights' information about δ after marginalising the lights (no prior), its σ per axis
  // (rad, m; +inf when I is singular), and the smallest singular value of Lᵀ·I·L (RigOffsetOptions), with its
  // direction (in δ's coordinates, unit in the default-σ metric).
  Matrix6d information = Matrix6d::Zero();
  Eigen::Matrix<double, 6, 1> sigma_data = Eigen::Matrix<double, 6, 1>::Zero();
  double min_singular_value = 0.0;
  Eigen::Matrix<double, 6, 1> weakest_direction = Eigen::Matrix<double, 6, 1>::Zero();  // prior-whitened
  int num_lights = 0;
  int num_rays = 0;
  double chi2 = 0.0;  // rays' whitened cost at the solution (without the prior's)
  int dof = 0;        // 2·rays − 3·lights − 6
};

// The joint problem: `lights` are ray index lists into `rays` (built from rv.rig_only, BuildRays), each a matched
// light; lights with fewer than 3 rays take no part. Never throws for data: a refusal is refined = false.
RigOffsetResult RefineRigOffset(const std::vector<BlobRay>& rays, const RigViews& rv,
                                const std::vector<std::vector<int>>& lights, const RigOffsetOptions& options);

// The covariance a light's position takes from the offset's, common to all its rays: G·Σ·Gᵀ with
// G = ∂X/∂δ = −A⁻¹·B of the light's rays (`members` into `rays`, built from rv.rig_only; A, B the whitened
// Gauss–Newton blocks at `x` for δ about rv.prior.T_rig_cam). A triangulation on rig-only poses plus this is the
// light's marginal covariance in the joint problem (its probes' pose errors independent, the offset's shared).
Eigen::Matrix3d CommonOffsetCovariance(const std::vector<BlobRay>& rays, const RigViews& rv,
                                       const std::vector<int>& members, const Eigen::Vector3d& x,
                                       const Matrix6d& offset_covariance);

}  // namespace lightcap::lights
