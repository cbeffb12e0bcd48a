// Bundle adjustment: Ceres problem assembly, robust solves with outlier rounds, statistics and covariance.
#include "host/calib/bundle_adjustment.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <variant>

#include "common/base/log.h"
#include "host/solve/glog_quiet.h"
#include "host/solve/pose_manifold.h"
#include "host/solve/reprojection_cost.h"
#include "host/solve/solver_options.h"

namespace lightcap::calib {
namespace {

LogCategory kLog("calib");

// Median of |r| for a 2-D standard Gaussian (Rayleigh distribution): √(2 ln 2).
constexpr double kRayleighMedian = 1.1774100225154747;
// Above this many free tangent parameters the dense SVD covariance (O(n³)) gives way to sparse QR.
constexpr int kMaxDenseCovarianceParameters = 2500;

bool AllFinite(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// Projection with plain doubles through the same functor the solver uses (so "fails" means the same thing).
bool Residual(const CalibrationModel& model, const double* K, const solve::PoseBlock& cam,
              const solve::PoseBlock& pattern, const Eigen::Vector2d& observed, const Eigen::Vector3d& p,
              Eigen::Vector2d* residual_px) {
  return std::visit(
      [&](const auto& m) {
        using Model = std::decay_t<decltype(m)>;
        const solve::ReprojectionCost<Model> cost(observed, 1.0, p);
        double r[2];
        if (!cost(K, cam.data(), pattern.data(), r)) return false;
        *residual_px = Eigen::Vector2d(r[0], r[1]);
        return residual_px->allFinite();
      },
      model);
}

ceres::CostFunction* MakeCost(const CalibrationModel& model, const Eigen::Vector2d& observed, double sigma,
                              const Eigen::Vector3d& p) {
  return std::visit(
      [&](const auto& m) -> ceres::CostFunction* {
        using Model = std::decay_t<decltype(m)>;
        return solve::ReprojectionCost<Model>::Create(observed, sigma, p);
      },
      model);
}

// The working copy of the estimate, in Ceres' parameter blocks.
struct Blocks {
  std::vector<std::vector<double>> K;
  std::vector<solve::PoseBlock> cam;
  std::vector<solve::PoseBlock> view;
  std::vector<bool> view_has_pose;
};

// State of each pattern point of each observation: used, rejected as outlier, or not projectable.
enum class PointState : unsigned char { kUse, kRejected, kFailed };

class Adjuster {
 public:
  Adjuster(const CalibrationData& data, const BundleAdjustmentOptions& options, CalibrationEstimate* estimate)
      : data_(data), options_(options), estimate_(estimate) {
    b_.K = estimate->intrinsics;
    for (const Rigid3d& T : estimate->T_world_cam) b_.cam.push_back(solve::ToPoseBlock(T));
    b_.view.resize(data.NumViews());
    b_.view_has_pose.assign(data.NumViews(), false);
    for (int v = 0; v < data.NumViews(); ++v) {
      if (v < static_cast<int>(estimate->T_world_pattern.size()) && estimate->T_world_pattern[v]) {
        b_.view[v] = solve::ToPoseBlock(*estimate->T_world_pattern[v]);
        b_.view_has_pose[v] = true;
      }
    }
    if (data.world_reference) {
      b_.view[data.world_reference->view] = solve::ToPoseBlock(data.world_reference->T_world_pattern);
      b_.view_has_pose[data.world_reference->view] = true;
    }
    state_.resize(data.observations.size());
    for (std::size_t i = 0; i < data.observations.size(); ++i) {
      state_[i].assign(data.observations[i].point_ids.size(), PointState::kUse);
    }
  }

  BundleAdjustmentSummary Run() {
    BundleAdjustmentSummary s;
    UpdateFailures();
    s.initial_cost = WhitenedCost();
    bool robust = options_.loss != RobustLoss::kNone;
    for (int round = 0;; ++round) {
      if (!Solve(robust, &s)) return Finish(std::move(s), false);
      const int rejected = RejectOutliers(&s);
      UpdateFailures();
      if (rejected > 0 && round + 1 < options_.max_outlier_rounds) continue;
      if (robust && options_.final_solve_without_loss) {
        robust = false;
        if (!Solve(false, &s)) return Finish(std::move(s), false);
        UpdateFailures();
      }
      break;
    }
    if (options_.compute_covariance) Covariance(&s);
    return Finish(std::move(s), true);
  }

 private:
  bool Usable(std::size_t obs) const {
    const PatternObservation& o = data_.observations[obs];
    return b_.view_has_pose[o.view];
  }

  // Marks the points that cannot be projected now as failed and the failed ones that project again as used.
  void UpdateFailures() {
    for (std::size_t i = 0; i < data_.observations.size(); ++i) {
      if (!Usable(i)) continue;
      const PatternObservation& o = data_.observations[i];
      for (std::size_t k = 0; k < o.point_ids.size(); ++k) {
        if (state_[i][k] == PointState::kRejected) continue;
        Eigen::Vector2d r;
        const bool ok = Residual(data_.cameras[o.camera].model, b_.K[o.camera].data(), b_.cam[o.camera],
                                 b_.view[o.view], o.image_points[k], data_.object_points[o.point_ids[k]], &r);
        state_[i][k] = ok ? PointState::kUse : PointState::kFailed;
      }
    }
  }

  double WhitenedCost() const {
    double cost = 0;
    ForEachUsed([&](std::size_t i, std::size_t k, const Eigen::Vector2d& r_px) {
      cost += 0.5 * r_px.squaredNorm() / (data_.observations[i].sigma_px * data_.observations[i].sigma_px);
      (void)k;
    });
    return cost;
  }

  template <typename Fn>
  void ForEachUsed(Fn&& fn) const {
    for (std::size_t i = 0; i < data_.observations.size(); ++i) {
      if (!Usable(i)) continue;
      const PatternObservation& o = data_.observations[i];
      for (std::size_t k = 0; k < o.point_ids.size(); ++k) {
        if (state_[i][k] != PointState::kUse) continue;
        Eigen::Vector2d r;
        if (Residual(data_.cameras[o.camera].model, b_.K[o.camera].data(), b_.cam[o.camera], b_.view[o.view],
                     o.image_points[k], data_.object_points[o.point_ids[k]], &r)) {
          fn(i, k, r);
        }
      }
    }
  }

  bool Solve(bool robust, BundleAdjustmentSummary* s) {
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    // The problem, its loss and manifolds live until the next solve: the covariance needs the last one.
    problem_.reset();
    subsets_.clear();
    problem_ = std::make_unique<ceres::Problem>(problem_options);
    ceres::Problem* problem = problem_.get();
    loss_.reset();
    if (robust) {
      const double a = options_.loss_scale_sigma;
      if (options_.loss == RobustLoss::kHuber) loss_ = std::make_unique<ceres::HuberLoss>(a);
      if (options_.loss == RobustLoss::kCauchy) loss_ = std::make_unique<ceres::CauchyLoss>(a);
    }
    ceres::LossFunction* loss = loss_.get();
    const Blocks before = b_;
    std::vector<bool> cam_used(data_.NumCameras(), false), view_used(data_.NumViews(), false);
    int points = 0;
    for (std::size_t i = 0; i < data_.observations.size(); ++i) {
      if (!Usable(i)) continue;
      const PatternObservation& o = data_.observations[i];
      for (std::size_t k = 0; k < o.point_ids.size(); ++k) {
        if (state_[i][k] != PointState::kUse) continue;
        problem->AddResidualBlock(
            MakeCost(data_.cameras[o.camera].model, o.image_points[k], o.sigma_px, data_.object_points[o.point_ids[k]]),
            loss, b_.K[o.camera].data(), b_.cam[o.camera].data(), b_.view[o.view].data());
        cam_used[o.camera] = view_used[o.view] = true;
        ++points;
      }
    }
    if (points == 0) {
      s->message = "no observation can be projected at the initial estimate";
      return false;
    }
    for (int c = 0; c < data_.NumCameras(); ++c) {
      if (!cam_used[c]) continue;
      problem->SetManifold(b_.cam[c].data(), &pose_manifold_);
      const IntrinsicsFreedom f = options_.freedom.empty() ? IntrinsicsFreedom{} : options_.freedom[c];
      const int n = static_cast<int>(b_.K[c].size());
      std::vector<int> fixed;
      if (f.fix_principal_point) {
        fixed.push_back(2);
        fixed.push_back(3);
      }
      if (f.num_free_distortion >= 0) {
        for (int j = 4 + f.num_free_distortion; j < n; ++j) fixed.push_back(j);
      }
      if (f.fix_all || static_cast<int>(fixed.size()) == n) {
        problem->SetParameterBlockConstant(b_.K[c].data());
      } else if (!fixed.empty()) {
        subsets_.push_back(std::make_unique<ceres::SubsetManifold>(n, fixed));
        problem->SetManifold(b_.K[c].data(), subsets_.back().get());
      }
    }
    for (int v = 0; v < data_.NumViews(); ++v) {
      if (view_used[v]) problem->SetManifold(b_.view[v].data(), &pose_manifold_);
    }
    if (data_.world_reference && view_used[data_.world_reference->view]) {
      problem->SetParameterBlockConstant(b_.view[data_.world_reference->view].data());
    } else if (!data_.world_reference && cam_used[0]) {
      problem->SetParameterBlockConstant(b_.cam[0].data());
    }

    ceres::Solver::Options solver;
    // Schur complement on the pattern poses (each residual touches one), the cameras' blocks in the reduced
    // system; when every camera block is held (pose-only refinement), the views are independent and a sparse
    // Cholesky of the block-diagonal normal equations does it.
    int num_cams_used = 0, num_free_camera_blocks = 0;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (int v = 0; v < data_.NumViews(); ++v) {
      if (view_used[v]) ordering->AddElementToGroup(b_.view[v].data(), 0);
    }
    for (int c = 0; c < data_.NumCameras(); ++c) {
      if (!cam_used[c]) continue;
      ++num_cams_used;
      for (double* block : {b_.K[c].data(), b_.cam[c].data()}) {
        ordering->AddElementToGroup(block, 1);
        if (!problem->IsParameterBlockConstant(block)) ++num_free_camera_blocks;
      }
    }
    if (num_free_camera_blocks == 0) {
      solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    } else {
      solver.linear_solver_type = num_cams_used <= 4 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
      solver.linear_solver_ordering = ordering;
    }
    solver.max_num_iterations = options_.max_num_iterations;
    solver.function_tolerance = options_.function_tolerance;
    solver.parameter_tolerance = options_.parameter_tolerance;
    solver.gradient_tolerance = options_.gradient_tolerance;
    solver.num_threads = options_.num_threads;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    {
      // Ceres' glog warnings (a rejected step, a failed factorisation it recovers from) are not for the user; the
      // outcome is in the summary.
      const solve::GlogQuiet quiet;
      ceres::Solve(solver, problem, &summary);
    }
    s->iterations += static_cast<int>(summary.iterations.size());
    ++s->num_solves;
    s->message = summary.message;
    s->num_parameters = summary.num_effective_parameters_reduced;
    LC_LOG(kLog, Debug) << "solve " << s->num_solves << (robust ? " (robust)" : "") << ": " << summary.BriefReport();
    bool finite = true;
    for (const auto& K : b_.K) finite = finite && AllFinite(K.data(), K.size());
    for (const auto& c : b_.cam) finite = finite && AllFinite(c.data(), 7);
    for (const auto& v : b_.view) finite = finite && AllFinite(v.data(), 7);
    if (!summary.IsSolutionUsable() || !finite) {
      b_ = before;
      s->message = "bundle adjustment failed: " + summary.message;
      return false;
    }
    cam_used_ = cam_used;
    return true;
  }

  int RejectOutliers(BundleAdjustmentSummary* s) {
    if (!(options_.outlier_threshold_sigma > 0)) return 0;
    std::vector<double> errors;
    ForEachUsed([&](std::size_t i, std::size_t, const Eigen::Vector2d& r) {
      errors.push_back(r.norm() / data_.observations[i].sigma_px);
    });
    if (errors.empty()) return 0;
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    const double scale = std::max(1.0, errors[errors.size() / 2] / kRayleighMedian);
    const double threshold = options_.outlier_threshold_sigma * scale;
    std::vector<std::pair<std::size_t, std::size_t>> outliers;
    ForEachUsed([&](std::size_t i, std::size_t k, const Eigen::Vector2d& r) {
      const PatternObservation& o = data_.observations[i];
      const double e = r.norm() / o.sigma_px;
      if (e > threshold) {
        outliers.emplace_back(i, k);
        s->rejected.push_back({o.camera, o.view, o.point_ids[k], r.norm(), e});
      }
    });
    for (const auto& [i, k] : outliers) state_[i][k] = PointState::kRejected;
    return static_cast<int>(outliers.size());
  }

  void Covariance(BundleAdjustmentSummary* s) {
    ceres::Problem* problem = problem_.get();
    const std::vector<bool>& cam_used = cam_used_;
    ceres::Covariance::Options options;
    options.num_threads = options_.num_threads;
    // Sparse QR of the Jacobian first (exact, fast: the Jacobian is block sparse); when it reports rank
    // deficiency and the problem is small enough, the dense SVD's pseudo-inverse below.
    options.algorithm_type = ceres::SPARSE_QR;
    // Every pair of the free camera blocks (pose, intrinsics), for the joint covariance.
    std::vector<double*> free_blocks;
    for (int c = 0; c < data_.NumCameras(); ++c) {
      if (!cam_used[c]) continue;
      if (!problem->IsParameterBlockConstant(b_.cam[c].data())) free_blocks.push_back(b_.cam[c].data());
      if (!problem->IsParameterBlockConstant(b_.K[c].data())) free_blocks.push_back(b_.K[c].data());
    }
    std::vector<std::pair<const double*, const double*>> blocks;
    for (std::size_t i = 0; i < free_blocks.size(); ++i)
      for (std::size_t j = i; j < free_blocks.size(); ++j) blocks.emplace_back(free_blocks[i], free_blocks[j]);
    s->intrinsics_covariance.assign(data_.NumCameras(), Eigen::MatrixXd());
    s->pose_covariance.assign(data_.NumCameras(), Eigen::Matrix<double, 6, 6>::Zero());
    // Ceres reports a rank-deficient problem through glog as an error; here it is an expected outcome, reported
    // in the summary, so glog is kept quiet for the call.
    const solve::GlogQuiet quiet;
    auto covariance = std::make_unique<ceres::Covariance>(options);
    bool ok = covariance->Compute(blocks, problem);
    if (!ok && problem->NumParameters() <= kMaxDenseCovarianceParameters) {
      // Nearly rank deficient (the rational model's numerator and denominator nearly cancel; a weakly seen camera):
      // the pseudo-inverse drops the directions below min_reciprocal_condition_number and keeps the rest.
      const int num_threads = options.num_threads;
      options = solve::DenseCovarianceOptions(solve::CovarianceRank::kPseudoInverse);
      options.num_threads = num_threads;
      covariance = std::make_unique<ceres::Covariance>(options);
      ok = covariance->Compute(blocks, problem);
      s->covariance_message =
          "the problem is nearly rank deficient: σs from the pseudo-inverse, which leaves out "
          "the parameter combinations the data do not determine";
    }
    if (!ok) {
      s->covariance_ok = false;
      s->covariance_message =
          "covariance not computable: the problem is rank deficient (a parameter the data do not "
          "determine, e.g. a camera with too few or too similar views)";
      return;
    }
    JointCovariance(*covariance, free_blocks, s);
    for (int c = 0; c < data_.NumCameras(); ++c) {
      const int nk = static_cast<int>(b_.K[c].size());
      s->intrinsics_covariance[c] = Eigen::MatrixXd::Zero(nk, nk);
      if (!cam_used[c]) continue;
      if (!problem->IsParameterBlockConstant(b_.K[c].data())) {
        const int tk = problem->ParameterBlockTangentSize(b_.K[c].data());
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(tk, tk);
        covariance->GetCovarianceBlockInTangentSpace(b_.K[c].data(), b_.K[c].data(), m.data());
        if (tk == nk) s->intrinsics_covariance[c] = m;
      }
      if (!problem->IsParameterBlockConstant(b_.cam[c].data())) {
        Eigen::Matrix<double, 6, 6, Eigen::RowMajor> m;
        covariance->GetCovarianceBlockInTangentSpace(b_.cam[c].data(), b_.cam[c].data(), m.data());
        s->pose_covariance[c] = m;
      }
    }
    s->covariance_ok = true;
  }

  // s->joint_covariance from the computed pair blocks: pose blocks in their tangent (the manifold's), intrinsics in
  // their ambient model order (a subset manifold's tangent mapped back by its plus Jacobian: fixed parameters get 0).
  void JointCovariance(const ceres::Covariance& covariance, const std::vector<double*>& free_blocks,
                       BundleAdjustmentSummary* s) const {
    const ceres::Problem& problem = *problem_;
    std::map<const double*, int> row_of;
    std::map<const double*, Eigen::MatrixXd> to_ambient;  // intrinsics: ambient × tangent
    int n = 0;
    for (int c = 0; c < data_.NumCameras(); ++c) {
      row_of[b_.cam[c].data()] = n;
      n += 6;
      row_of[b_.K[c].data()] = n;
      n += static_cast<int>(b_.K[c].size());
    }
    for (int c = 0; c < data_.NumCameras(); ++c) {
      const double* b = b_.K[c].data();
      if (std::find(free_blocks.begin(), free_blocks.end(), b) == free_blocks.end()) continue;
      const int nk = problem.ParameterBlockSize(b), tk = problem.ParameterBlockTangentSize(b);
      Eigen::MatrixXd J = Eigen::MatrixXd::Identity(nk, tk);
      if (const ceres::Manifold* m = problem.GetManifold(b)) {
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Jr(nk, tk);
        m->PlusJacobian(b, Jr.data());
        J = Jr;
      }
      to_ambient[b] = J;
    }
    s->joint_covariance = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t i = 0; i < free_blocks.size(); ++i) {
      for (std::size_t j = i; j < free_blocks.size(); ++j) {
        const double *a = free_blocks[i], *b = free_blocks[j];
        const int ta = problem.ParameterBlockTangentSize(a), tb = problem.ParameterBlockTangentSize(b);
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(ta, tb);
        covariance.GetCovarianceBlockInTangentSpace(a, b, m.data());
        Eigen::MatrixXd block = m;
        if (to_ambient.count(a)) block = to_ambient.at(a) * block;
        if (to_ambient.count(b)) block = block * to_ambient.at(b).transpose();
        s->joint_covariance.block(row_of[a], row_of[b], block.rows(), block.cols()) = block;
        s->joint_covariance.block(row_of[b], row_of[a], block.cols(), block.rows()) = block.transpose();
      }
    }
  }

  BundleAdjustmentSummary Finish(BundleAdjustmentSummary s, bool ok) {
    s.success = ok;
    const int nc = data_.NumCameras(), nv = data_.NumViews();
    std::vector<double> cam_sq(nc, 0), view_sq(nv, 0);
    s.camera_num_points.assign(nc, 0);
    s.view_num_points.assign(nv, 0);
    double total_sq = 0, cost = 0;
    int total = 0;
    s.residuals.clear();
    s.projection_failures.clear();
    s.num_views_without_pose = 0;
    for (std::size_t i = 0; i < data_.observations.size(); ++i) {
      const PatternObservation& o = data_.observations[i];
      if (!Usable(i)) {
        ++s.num_views_without_pose;
        continue;
      }
      for (std::size_t k = 0; k < o.point_ids.size(); ++k) {
        Eigen::Vector2d r;
        const bool ok_proj = Residual(data_.cameras[o.camera].model, b_.K[o.camera].data(), b_.cam[o.camera],
                                      b_.view[o.view], o.image_points[k], data_.object_points[o.point_ids[k]], &r);
        if (!ok_proj) {
          s.projection_failures.push_back({o.camera, o.view, o.point_ids[k]});
          continue;
        }
        const bool inlier = state_[i][k] == PointState::kUse;
        s.residuals.push_back({o.camera, o.view, o.point_ids[k], r, inlier});
        if (!inlier) continue;
        const double e2 = r.squaredNorm();
        cam_sq[o.camera] += e2;
        view_sq[o.view] += e2;
        ++s.camera_num_points[o.camera];
        ++s.view_num_points[o.view];
        total_sq += e2;
        ++total;
        cost += 0.5 * e2 / (o.sigma_px * o.sigma_px);
      }
    }
    s.camera_rms_px.assign(nc, 0);
    s.view_rms_px.assign(nv, 0);
    for (int c = 0; c < nc; ++c) {
      if (s.camera_num_points[c] > 0) s.camera_rms_px[c] = std::sqrt(cam_sq[c] / s.camera_num_points[c]);
    }
    for (int v = 0; v < nv; ++v) {
      if (s.view_num_points[v] > 0) s.view_rms_px[v] = std::sqrt(view_sq[v] / s.view_num_points[v]);
    }
    s.rms_px = total > 0 ? std::sqrt(total_sq / total) : 0;
    s.final_cost = cost;
    s.num_residuals = 2 * total;
    s.degrees_of_freedom = s.num_residuals - s.num_parameters;
    s.variance_factor = s.degrees_of_freedom > 0 ? 2 * cost / s.degrees_of_freedom : 0;
    if (s.covariance_ok && options_.scale_covariance_by_variance_factor && s.variance_factor > 0) {
      for (auto& m : s.intrinsics_covariance) m *= s.variance_factor;
      for (auto& m : s.pose_covariance) m *= s.variance_factor;
      s.joint_covariance *= s.variance_factor;
    }
    // Write back (only finite values ever reach the blocks, see Solve).
    estimate_->intrinsics = b_.K;
    for (int c = 0; c < nc; ++c) estimate_->T_world_cam[c] = solve::FromPoseBlock(b_.cam[c]);
    estimate_->T_world_pattern.resize(nv);
    for (int v = 0; v < nv; ++v) {
      if (b_.view_has_pose[v]) estimate_->T_world_pattern[v] = solve::FromPoseBlock(b_.view[v]);
    }
    return s;
  }

  const CalibrationData& data_;
  const BundleAdjustmentOptions& options_;
  CalibrationEstimate* estimate_;
  Blocks b_;
  std::vector<std::vector<PointState>> state_;
  solve::PoseManifold pose_manifold_;
  std::unique_ptr<ceres::Problem> problem_;
  std::unique_ptr<ceres::LossFunction> loss_;
  std::vector<std::unique_ptr<ceres::SubsetManifold>> subsets_;
  std::vector<bool> cam_used_;
};

}  // namespace

bool BundleAdjustmentOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(loss_scale_sigma > 0) || !std::isfinite(loss_scale_sigma)) return fail("loss_scale_sigma must be > 0");
  if (!(outlier_threshold_sigma >= 0) || !std::isfinite(outlier_threshold_sigma)) {
    return fail("outlier_threshold_sigma must be ≥ 0 (0 = no rejection)");
  }
  if (max_outlier_rounds < 1) return fail("max_outlier_rounds must be ≥ 1");
  if (max_num_iterations < 1) return fail("max_num_iterations must be ≥ 1");
  if (!(function_tolerance >= 0) || !(parameter_tolerance >= 0) || !(gradient_tolerance >= 0)) {
    return fail("tolerances must be ≥ 0");
  }
  if (num_threads < 1) return fail("num_threads must be ≥ 1");
  return true;
}

BundleAdjustmentSummary BundleAdjust(const CalibrationData& data, const BundleAdjustmentOptions& options,
                                     CalibrationEstimate* estimate) {
  BundleAdjustmentSummary s;
  std::string why;
  if (!options.Check(&why)) {
    s.message = "invalid bundle adjustment options: " + why;
    return s;
  }
  if (!options.freedom.empty() && static_cast<int>(options.freedom.size()) != data.NumCameras()) {
    s.message = "invalid bundle adjustment options: freedom needs one entry per camera";
    return s;
  }
  if (static_cast<int>(estimate->intrinsics.size()) != data.NumCameras() ||
      static_cast<int>(estimate->T_world_cam.size()) != data.NumCameras()) {
    s.message = "the estimate does not have one entry per camera";
    return s;
  }
  for (int c = 0; c < data.NumCameras(); ++c) {
    const auto& K = estimate->intrinsics[c];
    if (static_cast<int>(K.size()) != ModelNumParams(data.cameras[c].model) || !AllFinite(K.data(), K.size())) {
      s.message = CameraName(data, c) + ": initial intrinsics have the wrong size or are not finite";
      return s;
    }
  }
  Adjuster adjuster(data, options, estimate);
  return adjuster.Run();
}

bool ProjectPatternPoint(const CalibrationData& data, const CalibrationEstimate& estimate, int camera, int view,
                         const Eigen::Vector3d& p_pattern, Eigen::Vector2d* uv) {
  if (view < 0 || view >= static_cast<int>(estimate.T_world_pattern.size()) || !estimate.T_world_pattern[view]) {
    return false;
  }
  const Eigen::Vector3d p_cam = estimate.T_world_cam[camera].Inverse() * (*estimate.T_world_pattern[view] * p_pattern);
  return ProjectPoint(data.cameras[camera].model, estimate.intrinsics[camera].data(), p_cam, uv);
}

}  // namespace lightcap::calib
