// Triangulation of one light from its blob rays (DESIGN §2.3, docs/lights.md "Triangulation").
//
// Linear least squares on the rays, Σ(I − d·dᵀ)·X = Σ(I − d·dᵀ)·P, then Ceres (Levenberg–Marquardt) on the whitened
// angular residuals of every ray (probe_rays.h); rays beyond the gate at the solution are dropped and the problem
// solved again. Covariance of X from ceres::Covariance of the whitened problem: centroid σ and probe pose covariance.
//
//   const TriangulationResult t = TriangulateLight(rays, views, {3, 17, 42}, {});
//   if (t.ok) use(t.position_m, t.covariance);
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "host/lights/probe_rays.h"

namespace lightcap::lights {

struct TriangulationOptions {
  double gate_sigma = 5.0;  // whitened angular distance beyond which a ray is dropped
  // The gate's floor for a systematic pose error (rad, ≥ 0): s²·I added to every ray's covariance in the gate
  // tests only — the weights, the covariance of X and χ² stay the exact model's, so a systematic error still
  // shows in χ² (docs/lights.md "Matching"). Set by MatchBlobs from the evidence; 0 = the exact model.
  double systematic_sigma_rad = 0.0;
  // The light is degenerate when no two of its rays meet at this angle or more (depth along the rays undetermined).
  double min_triangulation_angle_deg = 1.0;
  double min_distance_m = 0.1;  // the light must lie this far in front of every ray
  bool refine = true;           // Ceres refinement and covariance (false: the linear solution only, no covariance)
  bool Check(std::string* why) const;
};

struct TriangulationResult {
  bool ok = false;
  std::string problem;  // one line when !ok
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m², world
  std::vector<int> rays;           // the rays used (indices into the ray list), at most one per probe view
  std::vector<int> rejected;       // rays dropped by the gate
  double chi2 = 0.0;               // Σ whitened r² at the solution
  int dof = 0;                     // 2·rays − 3
  double rms_deg = 0.0;            // RMS of ‖r‖ over the rays, degrees
  double max_miss_deg = 0.0;       // largest ‖r‖ over the rays, degrees
  double max_ray_angle_deg = 0.0;  // largest angle between two of the rays
};

// The linear least-squares point of `members` (no checks); false when the system is singular.
bool LinearTriangulation(const std::vector<BlobRay>& rays, const std::vector<int>& members, Eigen::Vector3d* x);

// Triangulates `members` (indices into `rays`; views indexes by BlobRay::view). Needs ≥ 2 rays of distinct views.
TriangulationResult TriangulateLight(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views,
                                     const std::vector<int>& members, const TriangulationOptions& options);

}  // namespace lightcap::lights
