// Geometry of registration: rays, their intersection, rigid fits of point sets, collinearity; the probe pose
// composed with its covariance (ComposeProbePose, rig_registration.h).
#include "host/register/rig_geometry.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>

#include "host/register/rig_registration.h"

namespace lightcap::reg {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

// Least-squares point closest to rays (o_i, d_i), d_i unit: Σ (I − d dᵀ)(X − o) = 0. False when the rays are
// (nearly) parallel.
bool IntersectRays(const std::vector<Eigen::Vector3d>& origins, const std::vector<Eigen::Vector3d>& dirs,
                   Eigen::Vector3d* X) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - dirs[i] * dirs[i].transpose();
    A += P;
    b += P * origins[i];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(A, Eigen::EigenvaluesOnly);
  if (es.eigenvalues()(0) < 1e-8 * dirs.size()) return false;  // parallel rays: no depth
  *X = A.ldlt().solve(b);
  return X->allFinite();
}

double RayDistance(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& X, double* depth) {
  const Eigen::Vector3d v = X - o;
  *depth = v.dot(d);
  return (v - *depth * d).norm();
}

// Rigid (no scale) Umeyama fit dst ≈ T·src; max residual in *max_residual.
bool FitRigid(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, Rigid3d* T,
              double* max_residual, std::vector<double>* residuals) {
  const int n = static_cast<int>(src.size());
  Eigen::Matrix3Xd S(3, n), D(3, n);
  for (int i = 0; i < n; ++i) {
    S.col(i) = src[i];
    D.col(i) = dst[i];
  }
  const Eigen::Matrix4d M = Eigen::umeyama(S, D, false);
  if (!M.allFinite()) return false;
  Rigid3d fit;
  if (!Rigid3d::FromMatrix4(M, &fit, nullptr, 1e-6)) return false;
  *T = fit;
  *max_residual = 0;
  if (residuals) residuals->clear();
  for (int i = 0; i < n; ++i) {
    const double r = (fit * src[i] - dst[i]).norm();
    *max_residual = std::max(*max_residual, r);
    if (residuals) residuals->push_back(r);
  }
  return true;
}

// Largest distance of the points from their best-fit line.
double LineDeviation(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);
  const Eigen::Vector3d axis = es.eigenvectors().col(2);
  double dev = 0;
  for (const auto& p : pts) dev = std::max(dev, ((p - mean) - (p - mean).dot(axis) * axis).norm());
  return dev;
}

void ComposeProbePose(const Rigid3d& T_world_rig, const Eigen::Matrix<double, 6, 6>& cov_world_rig,
                      const Rigid3d& T_rig_cam, const Eigen::Matrix<double, 6, 6>& cov_rig_cam, Rigid3d* T_world_cam,
                      Eigen::Matrix<double, 6, 6>* cov_world_cam) {
  // R_wc·Exp(ω) = R_wr·Exp(ω_r)·R_rc·Exp(ω_c) ⇒ ω ≈ R_rcᵀ·ω_r + ω_c;
  // t_wc + υ = R_wr·Exp(ω_r)·(t_rc + υ_c) + t_wr + υ_r ⇒ υ ≈ υ_r − R_wr·[t_rc]×·ω_r + R_wr·υ_c.
  *T_world_cam = T_world_rig * T_rig_cam;
  const Eigen::Matrix3d R_wr = T_world_rig.rotation.toRotationMatrix();
  const Eigen::Matrix3d R_rc = T_rig_cam.rotation.toRotationMatrix();
  Eigen::Matrix<double, 6, 6> Jr = Eigen::Matrix<double, 6, 6>::Zero(), Jc = Eigen::Matrix<double, 6, 6>::Zero();
  Jr.topLeftCorner<3, 3>() = R_rc.transpose();
  Jr.bottomLeftCorner<3, 3>() = -R_wr * Skew(T_rig_cam.translation);
  Jr.bottomRightCorner<3, 3>().setIdentity();
  Jc.topLeftCorner<3, 3>().setIdentity();
  Jc.bottomRightCorner<3, 3>() = R_wr;
  Eigen::Matrix<double, 6, 6> cov = Jr * cov_world_rig * Jr.transpose() + Jc * cov_rig_cam * Jc.transpose();
  *cov_world_cam = 0.5 * (cov + cov.transpose());
}

}  // namespace lightcap::reg
