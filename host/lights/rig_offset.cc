// The rig offset T_rig_cam from the lights: the joint problem (lights' positions + one shared 6-DOF increment with
// its prior), its information after marginalising the lights, the refusal rule.
#include "host/lights/rig_offset.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>

#include "common/base/error.h"
#include "host/lights/light_triangulation.h"
#include "host/solve/solver_options.h"

namespace lightcap::lights {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// J_r, J_c of ComposeProbePose (rig_registration.h): δ_cam = J_r·δ_rig + J_c·δ_offset.
Matrix6d RigJacobian(const Rigid3d& T_world_rig, const Rigid3d& T_rig_cam) {
  Matrix6d j = Matrix6d::Zero();
  j.topLeftCorner<3, 3>() = T_rig_cam.rotation.toRotationMatrix().transpose();
  j.bottomLeftCorner<3, 3>() = -T_world_rig.rotation.toRotationMatrix() * Skew(T_rig_cam.translation);
  j.bottomRightCorner<3, 3>().setIdentity();
  return j;
}

Matrix6d OffsetJacobian(const Rigid3d& T_world_rig) {
  Matrix6d j = Matrix6d::Zero();
  j.topLeftCorner<3, 3>().setIdentity();
  j.bottomRightCorner<3, 3>() = T_world_rig.rotation.toRotationMatrix();
  return j;
}

Matrix6d ClampPsd(const Matrix6d& m) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (m + m.transpose()));
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
}

// r_w = W·(f1·x_c, f2·x_c)/(b·x_c), x_c = Exp(−ω)·R_rcᵀ·(R_wrᵀ·(X − t_wr) − t_rc − υ): the ray's residual of
// probe_rays.h with the camera pose T_world_rig · (R_rc·Exp(ω), t_rc + υ).
struct JointRayCost {
  JointRayCost(const BlobRay& ray, const Rigid3d& T_world_rig, const Rigid3d& T_rig_cam, const Eigen::Matrix2d& w)
      : w_(w), b_(ray.bearing_cam), t_wr_(T_world_rig.translation), t_rc_(T_rig_cam.translation) {
    const Eigen::Matrix3d R_wr = T_world_rig.rotation.toRotationMatrix();
    const Eigen::Matrix3d R_rc = T_rig_cam.rotation.toRotationMatrix();
    a_ = R_rc.transpose() * R_wr.transpose();
    rct_ = R_rc.transpose();
    f_ = (R_wr * R_rc).transpose() * ray.basis;  // the ray's tangent basis in the camera frame
  }
  template <typename T>
  bool operator()(const T* x, const T* delta, T* residual) const {
    T y[3], xc[3];
    const T v[3] = {x[0] - t_wr_.x(), x[1] - t_wr_.y(), x[2] - t_wr_.z()};
    const T u[3] = {T(t_rc_.x()) + delta[3], T(t_rc_.y()) + delta[4], T(t_rc_.z()) + delta[5]};
    for (int i = 0; i < 3; ++i)  // R_rcᵀ·(R_wrᵀ·v − u) = a·v − R_rcᵀ·u
      y[i] = a_(i, 0) * v[0] + a_(i, 1) * v[1] + a_(i, 2) * v[2] -
             (rct_(i, 0) * u[0] + rct_(i, 1) * u[1] + rct_(i, 2) * u[2]);
    const T minus_omega[3] = {-delta[0], -delta[1], -delta[2]};
    ceres::AngleAxisRotatePoint(minus_omega, y, xc);
    const T bz = b_.x() * xc[0] + b_.y() * xc[1] + b_.z() * xc[2];
    if (!(bz > T(1e-9))) return false;
    T r[2];
    for (int k = 0; k < 2; ++k) r[k] = (f_(0, k) * xc[0] + f_(1, k) * xc[1] + f_(2, k) * xc[2]) / bz;
    residual[0] = w_(0, 0) * r[0] + w_(0, 1) * r[1];
    residual[1] = w_(1, 0) * r[0] + w_(1, 1) * r[1];
    return true;
  }
  Eigen::Matrix2d w_;
  Eigen::Vector3d b_, t_wr_, t_rc_;
  Eigen::Matrix3d a_, rct_;
  Eigen::Matrix<double, 3, 2> f_;
};

// W_p·δ with W_pᵀ·W_p = Σ_prior⁻¹: the prior of the increment (its mean is 0, the prior's own T_rig_cam).
struct PriorCost {
  explicit PriorCost(const Matrix6d& w) : w_(w) {}
  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    for (int i = 0; i < 6; ++i) {
      residual[i] = T(0);
      for (int k = 0; k < 6; ++k) residual[i] += w_(i, k) * delta[k];
    }
    return true;
  }
  Matrix6d w_;
};

struct Block {
  ceres::CostFunction* cost;  // owned by the problem
  int light;
};

struct Joint {
  std::vector<Eigen::Vector3d> x;  // per light
  std::vector<std::vector<int>> members;
  double delta[6] = {0, 0, 0, 0, 0, 0};
};

// One solve of the joint problem with the rays whitened at the current points; the ray blocks for the information.
bool SolveOnce(const std::vector<BlobRay>& rays, const RigViews& rv, const Matrix6d& prior_w, Joint* j,
               std::vector<Block>* blocks, std::unique_ptr<ceres::Problem>* keep) {
  auto problem = std::make_unique<ceres::Problem>();
  blocks->clear();
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (std::size_t l = 0; l < j->members.size(); ++l) {
    for (int i : j->members[l]) {
      Eigen::Matrix2d w;
      if (!WhiteningMatrix(RayCovarianceAt(rays[i], rv.rig_only[rays[i].view], j->x[l]), &w)) return false;
      auto* functor = new JointRayCost(rays[i], rv.T_world_rig[rays[i].view], rv.prior.T_rig_cam, w);
      auto* cost = new ceres::AutoDiffCostFunction<JointRayCost, 2, 3, 6>(functor);
      problem->AddResidualBlock(cost, nullptr, j->x[l].data(), j->delta);
      blocks->push_back({cost, static_cast<int>(l)});
    }
    ordering->AddElementToGroup(j->x[l].data(), 0);
  }
  problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 6, 6>(new PriorCost(prior_w)), nullptr,
                            j->delta);
  ordering->AddElementToGroup(j->delta, 1);
  ceres::Solver::Options options = solve::DenseSolverOptions(ceres::DENSE_SCHUR, 50, {1e-12, 1e-10, 1e-12});
  options.linear_solver_ordering.reset(ordering);
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem.get(), &summary);
  *keep = std::move(problem);
  return summary.IsSolutionUsable();
}

// The rays' information about δ after marginalising every light (Schur complement), and their χ².
Matrix6d MarginalInformation(const std::vector<Block>& blocks, Joint& j, double* chi2) {
  const std::size_t n = j.members.size();
  std::vector<Eigen::Matrix3d> a(n, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Matrix<double, 3, 6>> b(n, Eigen::Matrix<double, 3, 6>::Zero());
  Matrix6d c = Matrix6d::Zero();
  *chi2 = 0;
  for (const Block& blk : blocks) {
    const double* params[2] = {j.x[blk.light].data(), j.delta};
    double res[2];
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jx;
    Eigen::Matrix<double, 2, 6, Eigen::RowMajor> jd;
    double* jac[2] = {jx.data(), jd.data()};
    if (!blk.cost->Evaluate(params, res, jac)) continue;
    *chi2 += res[0] * res[0] + res[1] * res[1];
    a[blk.light] += jx.transpose() * jx;
    b[blk.light] += jx.transpose() * jd;
    c += jd.transpose() * jd;
  }
  for (std::size_t l = 0; l < n; ++l) c -= b[l].transpose() * a[l].inverse() * b[l];
  return 0.5 * (c + c.transpose());
}

std::string AxisName(int i) {
  static const char* kNames[6] = {"rotation about the camera x axis", "rotation about the camera y axis",
                                  "rotation about the camera z axis", "translation along the rig x axis",
                                  "translation along the rig y axis", "translation along the rig z axis"};
  return kNames[i];
}

// Observability of the offset: the prior-whitened information's smallest eigenvalue and its direction, σ per axis.
void Observability(const Matrix6d& info, const Matrix6d& prior_cov, RigOffsetResult* r) {
  r->information = info;
  const Matrix6d l = prior_cov.llt().matrixL();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(l.transpose() * info * l);
  r->min_singular_value = std::max(0.0, es.eigenvalues()(0));
  r->weakest_direction = l * es.eigenvectors().col(0);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> ei(info);
  const double top = std::max(ei.eigenvalues()(5), 1e-300);
  for (int i = 0; i < 6; ++i) r->sigma_data(i) = std::numeric_limits<double>::infinity();
  if (ei.eigenvalues()(0) > 1e-12 * top) {
    const Matrix6d inv =
        ei.eigenvectors() * ei.eigenvalues().cwiseInverse().asDiagonal() * ei.eigenvectors().transpose();
    for (int i = 0; i < 6; ++i) r->sigma_data(i) = std::sqrt(std::max(0.0, inv(i, i)));
  }
}

std::string WeakestAxis(const RigOffsetResult& r, const Matrix6d& prior_cov) {
  // The axis the weakest direction leans on most, each axis in units of its prior σ.
  int best = 0;
  double best_v = -1;
  for (int i = 0; i < 6; ++i) {
    const double v = std::abs(r.weakest_direction(i)) / std::sqrt(prior_cov(i, i));
    if (v > best_v) {
      best_v = v;
      best = i;
    }
  }
  return AxisName(best);
}

}  // namespace

Matrix6d DefaultRigOffsetCovariance() {
  const double r = 5.0 / kRadToDeg, t = 0.05;
  Matrix6d c = Matrix6d::Zero();
  c.diagonal() << r * r, r * r, r * r, t * t, t * t, t * t;
  return c;
}

RigViews SplitRigViews(const std::vector<ProbeView>& views, const RigOffsetPrior& prior) {
  RigViews rv;
  rv.prior = prior;
  for (const ProbeView& v : views) {
    const std::string where = "probe " + std::to_string(v.probe_index);
    if (!v.T_world_rig) throw InputError(where + ": no T_world_rig (the rig offset's refinement needs the rig pose)");
    const Rigid3d composed = *v.T_world_rig * prior.T_rig_cam;
    if ((composed.translation - v.T_world_cam.translation).norm() > 1e-6 ||
        composed.rotation.angularDistance(v.T_world_cam.rotation) > 1e-6)
      throw InputError(where + ": T_world_cam is not T_world_rig * T_rig_cam of the prior (" + prior.source +
                       "): the poses were registered with another T_rig_cam");
    ProbeView r = v;
    const Matrix6d jc = OffsetJacobian(*v.T_world_rig);
    r.covariance = ClampPsd(v.covariance - jc * prior.composed_covariance * jc.transpose());
    rv.rig_only.push_back(r);
    rv.T_world_rig.push_back(*v.T_world_rig);
  }
  return rv;
}

std::vector<ProbeView> ComposeViews(const RigViews& rv, const Rigid3d& T_rig_cam, const Matrix6d& covariance) {
  std::vector<ProbeView> out = rv.rig_only;
  for (std::size_t i = 0; i < out.size(); ++i) {
    // The rig's own covariance back from the rig-only camera covariance (J_r is invertible), then recomposed.
    const Matrix6d jr0 = RigJacobian(rv.T_world_rig[i], rv.prior.T_rig_cam);
    const Matrix6d jr0_inv = jr0.inverse();
    const Matrix6d rig = jr0_inv * rv.rig_only[i].covariance * jr0_inv.transpose();
    const Matrix6d jr = RigJacobian(rv.T_world_rig[i], T_rig_cam);
    const Matrix6d jc = OffsetJacobian(rv.T_world_rig[i]);
    const Matrix6d c = jr * rig * jr.transpose() + jc * covariance * jc.transpose();
    out[i].T_world_cam = rv.T_world_rig[i] * T_rig_cam;
    out[i].covariance = 0.5 * (c + c.transpose());
  }
  return out;
}

RigOffsetResult RefineRigOffset(const std::vector<BlobRay>& rays, const RigViews& rv,
                                const std::vector<std::vector<int>>& lights, const RigOffsetOptions& options) {
  RigOffsetResult r;
  r.T_rig_cam = rv.prior.T_rig_cam;
  r.covariance = rv.prior.covariance;
  Joint j;
  for (const std::vector<int>& m : lights) {
    Eigen::Vector3d x;
    if (m.size() < 3 || !LinearTriangulation(rays, m, &x)) continue;
    j.members.push_back(m);
    j.x.push_back(x);
    r.num_rays += static_cast<int>(m.size());
  }
  r.num_lights = static_cast<int>(j.members.size());
  if (r.num_lights < options.min_lights) {
    r.reason = "rig offset kept (the prior, " + rv.prior.source + "): " + std::to_string(r.num_lights) +
               " light(s) seen by 3 or more probes; the offset needs " + std::to_string(options.min_lights) +
               " (one light's position absorbs it)";
    return r;
  }
  const Eigen::LLT<Matrix6d> prior_llt(rv.prior.covariance);
  if (prior_llt.info() != Eigen::Success) {
    r.reason = "rig offset kept: the prior's covariance (" + rv.prior.source + ") is not positive definite";
    return r;
  }
  const Matrix6d prior_l = prior_llt.matrixL();
  const Matrix6d prior_w = prior_l.inverse();
  std::vector<Block> blocks;
  std::unique_ptr<ceres::Problem> problem;
  // Whitened at the linear points, then again at the joint solution (the rig translation term depends on X).
  if (!SolveOnce(rays, rv, prior_w, &j, &blocks, &problem) || !SolveOnce(rays, rv, prior_w, &j, &blocks, &problem)) {
    r.reason = "rig offset kept (the prior, " + rv.prior.source + "): the joint solve failed";
    return r;
  }
  const Matrix6d info = MarginalInformation(blocks, j, &r.chi2);
  r.dof = 2 * r.num_rays - 3 * r.num_lights - 6;
  Observability(info, DefaultRigOffsetCovariance(), &r);
  if (r.min_singular_value < options.min_information_ratio) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "rig offset kept (the prior, %s): not observable from these lights: along its weakest direction "
                  "(mostly %s) their sigma is %.3g of the default nominal sigma (5 deg, 50 mm; needs <= %.3g); light "
                  "more lamps from probes spread in height, heading and tilt",
                  rv.prior.source.c_str(), WeakestAxis(r, DefaultRigOffsetCovariance()).c_str(),
                  1.0 / std::sqrt(std::max(r.min_singular_value, 1e-300)),
                  1.0 / std::sqrt(options.min_information_ratio));
    r.reason = buf;
    return r;
  }
  const Matrix6d post = (info + prior_w.transpose() * prior_w).inverse();
  for (int i = 0; i < 6; ++i) r.increment(i) = j.delta[i];
  const Eigen::Vector3d w = r.increment.head<3>();
  const Eigen::Quaterniond dq(w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized())
                                           : Eigen::AngleAxisd(0, Eigen::Vector3d::UnitX()));
  r.T_rig_cam = Rigid3d(rv.prior.T_rig_cam.rotation * dq, rv.prior.T_rig_cam.translation + r.increment.tail<3>());
  r.covariance = 0.5 * (post + post.transpose());
  r.refined = r.T_rig_cam.translation.allFinite() && r.covariance.allFinite();
  if (!r.refined) {
    r.T_rig_cam = rv.prior.T_rig_cam;
    r.covariance = rv.prior.covariance;
    r.reason = "rig offset kept: the joint solution is not finite";
  }
  return r;
}

Eigen::Matrix3d CommonOffsetCovariance(const std::vector<BlobRay>& rays, const RigViews& rv,
                                       const std::vector<int>& members, const Eigen::Vector3d& x,
                                       const Matrix6d& offset_covariance) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 6> b = Eigen::Matrix<double, 3, 6>::Zero();
  const double delta[6] = {0, 0, 0, 0, 0, 0};
  for (int i : members) {
    Eigen::Matrix2d w;
    if (!WhiteningMatrix(RayCovarianceAt(rays[i], rv.rig_only[rays[i].view], x), &w)) continue;
    const ceres::AutoDiffCostFunction<JointRayCost, 2, 3, 6> cost(
        new JointRayCost(rays[i], rv.T_world_rig[rays[i].view], rv.prior.T_rig_cam, w));
    const double* params[2] = {x.data(), delta};
    double res[2];
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> jx;
    Eigen::Matrix<double, 2, 6, Eigen::RowMajor> jd;
    double* jac[2] = {jx.data(), jd.data()};
    if (!cost.Evaluate(params, res, jac)) continue;
    a += jx.transpose() * jx;
    b += jx.transpose() * jd;
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (!lu.isInvertible()) return Eigen::Matrix3d::Zero();
  const Eigen::Matrix<double, 3, 6> g = -lu.solve(b);
  const Eigen::Matrix3d c = g * offset_covariance * g.transpose();
  return 0.5 * (c + c.transpose());
}

}  // namespace lightcap::lights
