// Bundle adjustment (Ceres) of every camera's intrinsics and pose and every pattern pose, with robust loss,
// iterative outlier rejection and the covariance of intrinsics and camera poses (DESIGN §2.1).
//
// Minimises ½ Σ ρ(|r|²) over the pattern points of all observations, r the whitened reprojection error of
// ReprojectionCost (σ units) and ρ the robust loss (Huber or Cauchy at loss_scale_sigma σ). After convergence,
// points whose error exceeds outlier_threshold_sigma · max(1, ŝ) are rejected, where ŝ = median(|r|) / 1.1774 is
// a robust estimate of the noise scale in σ units (1.1774 = √(2 ln 2), the median of |r| for 2-D unit Gaussian
// noise), so that a noise level above the stated σ does not turn good points into outliers; the problem is solved
// again until no point is rejected (at most max_outlier_rounds times). A last solve without the loss
// (final_solve_without_loss) makes the estimate the least-squares one on the inliers: its cost is then χ²
// distributed with num_residuals − num_parameters degrees of freedom when σ is right, and its covariance is the
// usual (JᵀJ)⁻¹.
//
// Gauge (7 degrees of freedom: the world frame): with a world reference view its pattern pose is held at the
// given T_world_pattern; otherwise camera 0 is held at the identity (world = camera 0's frame).
//
// Observations that cannot be projected at the current estimate (out of the model's domain) are left out of that
// solve and listed in projection_failures; views without a pose (nullopt) are left out and counted.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "host/calib/calibration_data.h"

namespace lightcap::calib {

enum class RobustLoss { kNone, kHuber, kCauchy };

// Which intrinsics of one camera stay fixed in a solve (staged initialisation uses it; the final BA frees all).
struct IntrinsicsFreedom {
  bool fix_all = false;
  bool fix_principal_point = false;
  // −1: every distortion coefficient free; n ≥ 0: only the first n (k1 first in both models, then k2).
  int num_free_distortion = -1;
};

struct BundleAdjustmentOptions {
  RobustLoss loss = RobustLoss::kHuber;
  // Where the loss leaves the quadratic, in σ units of the 2-D error. 3σ keeps 98.9 % of Gaussian points quadratic.
  double loss_scale_sigma = 3.0;
  // Rejection threshold in σ units (2-D error norm); 0 = no rejection. At 5σ a Gaussian point is rejected with
  // probability exp(−12.5) = 3.7e-6: less than one good point in 100 000 observations.
  double outlier_threshold_sigma = 5.0;
  int max_outlier_rounds = 4;
  bool final_solve_without_loss = true;
  int max_num_iterations = 200;
  // Relative tolerances of Ceres (cost decrease, step size, gradient). Tight: an estimate recovered from
  // noise-free data should be exact to ~1e-9.
  double function_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  int num_threads = 1;
  // Covariance of every camera's intrinsics and pose after the final solve (pattern poses are marginalised).
  bool compute_covariance = false;
  // Multiply the covariance by the a-posteriori variance factor 2·cost/dof: the σs then follow the noise the
  // residuals show, not the stated sigma_px (which for real detections is a guess).
  bool scale_covariance_by_variance_factor = true;
  // Empty: every intrinsic free. Otherwise one entry per camera.
  std::vector<IntrinsicsFreedom> freedom;

  // True when usable; otherwise false and *why (if not null) says which field is wrong.
  bool Check(std::string* why) const;
};

// A pattern point rejected as an outlier: whose, and how far off (at the solve that rejected it).
struct RejectedPoint {
  int camera = -1;
  int view = -1;
  int point_id = -1;
  double error_px = 0;
  double error_sigma = 0;
};

// A pattern point that could not be projected at the final estimate (outside the camera model's domain).
struct ProjectionFailure {
  int camera = -1;
  int view = -1;
  int point_id = -1;
};

// The reprojection error of one point at the final estimate (pixels), for reports and plots.
struct PointResidual {
  int camera = -1;
  int view = -1;
  int point_id = -1;
  Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();  // projected − observed
  bool inlier = true;
};

struct BundleAdjustmentSummary {
  bool success = false;
  std::string message;  // Ceres' termination message of the last solve, or what went wrong
  // Whitened costs ½ Σ |r|² (σ units², no loss) at the initial and final estimate, over the points used.
  double initial_cost = 0;
  double final_cost = 0;
  int iterations = 0;  // Ceres iterations, summed over the solves
  int num_solves = 0;
  int num_residuals = 0;       // 2 × points used in the final solve
  int num_parameters = 0;      // free tangent-space parameters
  int degrees_of_freedom = 0;  // num_residuals − num_parameters
  double variance_factor = 0;  // 2·final_cost / degrees_of_freedom (≈ 1 when sigma_px is right)
  double rms_px = 0;           // sqrt(Σ|e|² / N) over inlier points, OpenCV's definition
  std::vector<double> camera_rms_px;
  std::vector<int> camera_num_points;
  std::vector<double> view_rms_px;  // over every camera's inlier points of the view; 0 when none
  std::vector<int> view_num_points;
  int num_views_without_pose = 0;  // observations skipped because their view has no pose
  std::vector<RejectedPoint> rejected;
  std::vector<ProjectionFailure> projection_failures;
  std::vector<PointResidual> residuals;
  // Covariance (compute_covariance): per camera, of intrinsics (model order) and of the pose tangent
  // (ωx ωy ωz [rad, camera frame], υx υy υz [m, world]) as in pose_manifold.h; zero for a block held constant.
  bool covariance_ok = false;
  std::string covariance_message;
  std::vector<Eigen::MatrixXd> intrinsics_covariance;
  std::vector<Eigen::Matrix<double, 6, 6>> pose_covariance;
  // The joint covariance of every camera's parameters, cross terms included: per camera in data order its pose
  // tangent (6, as pose_covariance) then its intrinsics (model order, as intrinsics_covariance); zero rows and columns
  // for blocks held constant. Its diagonal blocks are pose_covariance and intrinsics_covariance.
  Eigen::MatrixXd joint_covariance;
};

// Runs the bundle adjustment from *estimate (every camera's intrinsics of the right size and finite) and
// writes the result back. On failure (summary.success false) *estimate keeps its last finite state; it never
// receives a NaN. Throws nothing for numerical trouble; the caller checks FindDataProblem before.
BundleAdjustmentSummary BundleAdjust(const CalibrationData& data, const BundleAdjustmentOptions& options,
                                     CalibrationEstimate* estimate);

// Pixel projection of pattern point p_pattern by camera `camera` of `estimate` in view `view`; false when the
// view has no pose or the point is outside the model's domain.
bool ProjectPatternPoint(const CalibrationData& data, const CalibrationEstimate& estimate, int camera, int view,
                         const Eigen::Vector3d& p_pattern, Eigen::Vector2d* uv);

}  // namespace lightcap::calib
