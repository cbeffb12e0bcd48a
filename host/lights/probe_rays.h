// Blob rays of registered fisheye probes (DESIGN §2.3): unprojection, world rays, and their angular uncertainty.
//
// A blob centroid is unprojected with the probe's Kannala–Brandt model to a unit bearing b (camera frame), then
// rotated into the world: the ray starts at the probe centre P = t_world_cam and runs along d = R_world_cam·b.
// Its angular residual against a point X is the gnomonic tangent-plane coordinate of X − P in the basis (e1, e2)
// of d: r(X) = (e1·(X − P), e2·(X − P)) / (d·(X − P)) (radians for small angles), defined for d·(X − P) > 0.
// Its 2×2 covariance (docs/lights.md "Rays"): the centroid σ through the unprojection's Jacobian, the probe pose's
// covariance (ω in the camera frame, υ in the world, docs/registration.md), the translation part depending on X.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/session/probe_files.h"

namespace lightcap::lights {

// One registered probe capture: its camera pose and covariance (probe_poses.yaml's convention:
// R_true = R̂·Exp(ω), ω in the camera frame (rad); t_true = t̂ + υ, υ in the world (m); order ω, υ).
struct ProbeView {
  int probe_index = 0;  // as in captures.yaml / blobs.yaml
  Rigid3d T_world_cam;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::optional<Rigid3d> T_world_rig;  // probe_poses.yaml's (the rig offset's refinement needs it, rig_offset.h)
};

// The ray of one blob.
struct BlobRay {
  int view = -1;                                                            // index into the ProbeView list
  int probe_index = 0;                                                      // blobs.yaml's probe_index
  int blob_index = 0;                                                       // position in that probe's blob list
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();                         // P, world (m)
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();                     // d, unit, world
  Eigen::Vector3d bearing_cam = Eigen::Vector3d::UnitZ();                   // b, unit, camera frame
  Eigen::Matrix<double, 3, 2> basis = Eigen::Matrix<double, 3, 2>::Zero();  // e1, e2 ⟂ d (world)
  double theta_rad = 0.0;  // zenith angle of the blob in the probe camera, atan2(ρ, z) of b
  // Covariance of r from the centroid and the pose rotation (rad²), independent of X.
  Eigen::Matrix2d covariance_fixed = Eigen::Matrix2d::Zero();
  // ∂r/∂ω (2×3) of the pose rotation, for the ω–υ cross terms.
  Eigen::Matrix<double, 2, 3> jacobian_rotation = Eigen::Matrix<double, 2, 3>::Zero();
  // Bounds for fast gating: √λmax(covariance_fixed) (rad) and √λmax of the pose's υ block (m).
  double sigma_fixed_rad = 0.0;
  double sigma_translation_m = 0.0;
  // σ²·J·Jᵀ of the bearing b from the centroid σ (camera frame, J = ∂b/∂px): the pose-independent part.
  Eigen::Matrix3d bearing_covariance_cam = Eigen::Matrix3d::Zero();
  // The blob itself.
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  double brightness_sum = 0.0;
  bool saturated = false;
};

// The rays of every blob of every probe that has a view (probes of `blobs` without a view are skipped and
// counted in *probes_without_pose). A centroid outside the model's domain is an InputError naming the probe and
// the blob. `centroid_sigma_px`: σ of each centroid coordinate (pixels, > 0).
std::vector<BlobRay> BuildRays(const CameraIntrinsics& probe_camera, const std::vector<ProbeView>& views,
                               const session::ProbeBlobs& blobs, double centroid_sigma_px,
                               int* probes_without_pose = nullptr);

// The same rays with the pose of their view in `views` (same order as the views BuildRays had): origin,
// direction, basis and covariances again, the unprojection kept (a refined rig offset, rig_offset.h).
std::vector<BlobRay> RaysWithViews(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views);

// r(X) of the header comment; false when X is not in front of the ray (d·(X − P) ≤ 1e-9 m).
bool AngularResidual(const BlobRay& ray, const Eigen::Vector3d& x, Eigen::Vector2d* r);

// The full 2×2 covariance of r at X (rad²): covariance_fixed plus the pose translation and cross terms.
Eigen::Matrix2d RayCovarianceAt(const BlobRay& ray, const ProbeView& view, const Eigen::Vector3d& x);

// rᵀ·Σ⁻¹·r at X with the full covariance; +inf when X is behind the ray, more than 0.1 rad off it (outside the
// first-order covariance's domain), or Σ is not positive definite. `systematic_sigma_rad` (s ≥ 0) adds s²·I to Σ:
// the matching gate's floor for a systematic pose error (docs/lights.md "Matching"); 0 = the exact model.
double WhitenedSquaredDistance(const BlobRay& ray, const ProbeView& view, const Eigen::Vector3d& x,
                               double systematic_sigma_rad = 0.0);

// A fast, conservative gate: ‖r(X)‖ ≤ gate·(sigma_fixed + s + sigma_translation/‖X − P‖) (Cauchy–Schwarz bound of
// the full covariance's largest axis, with the systematic floor s of WhitenedSquaredDistance). False when X is
// behind the ray.
bool WithinGateBound(const BlobRay& ray, const Eigen::Vector3d& x, double gate_sigma,
                     double systematic_sigma_rad = 0.0);

// The upper-triangular W with Wᵀ·W = Σ⁻¹ (whitening, r_w = W·r); false when Σ is not positive definite.
bool WhiteningMatrix(const Eigen::Matrix2d& covariance, Eigen::Matrix2d* w);

}  // namespace lightcap::lights
