// Blob rays of registered fisheye probes: unprojection, world rays, angular covariance.
#include "host/lights/probe_rays.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <map>

#include "common/base/error.h"

namespace lightcap::lights {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Two unit vectors completing d to a right-handed orthonormal basis.
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& d) {
  const Eigen::Vector3d helper = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = d.cross(helper).normalized();
  Eigen::Matrix<double, 3, 2> b;
  b.col(0) = e1;
  b.col(1) = d.cross(e1);
  return b;
}

double LargestEigenvalue(const Eigen::Matrix2d& m) {
  const double tr = m.trace(), det = m.determinant();
  return 0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
}

// ∂r/∂v at v = X − P: rows e_kᵀ/(d·v) − (e_k·v)·dᵀ/(d·v)².
Eigen::Matrix<double, 2, 3> ResidualJacobian(const BlobRay& ray, const Eigen::Vector3d& v) {
  const double dv = ray.direction.dot(v);
  Eigen::Matrix<double, 2, 3> j;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d e = ray.basis.col(k);
    j.row(k) = (e / dv - e.dot(v) / (dv * dv) * ray.direction).transpose();
  }
  return j;
}

// Origin, direction, basis, covariance_fixed and the gating bounds of `ray` from its bearing and `view`'s pose.
void SetRayPose(const ProbeView& view, BlobRay* ray) {
  const Eigen::Matrix3d R = view.T_world_cam.rotation.toRotationMatrix();
  ray->origin = view.T_world_cam.translation;
  ray->direction = (R * ray->bearing_cam).normalized();
  ray->basis = TangentBasis(ray->direction);
  const Eigen::Matrix<double, 3, 2> basis_cam = R.transpose() * ray->basis;
  ray->jacobian_rotation = -basis_cam.transpose() * Skew(ray->bearing_cam);
  ray->covariance_fixed =
      basis_cam.transpose() * ray->bearing_covariance_cam * basis_cam +
      ray->jacobian_rotation * view.covariance.topLeftCorner<3, 3>() * ray->jacobian_rotation.transpose();
  ray->sigma_fixed_rad = std::sqrt(LargestEigenvalue(ray->covariance_fixed));
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(view.covariance.bottomRightCorner<3, 3>());
  ray->sigma_translation_m = std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

}  // namespace

std::vector<BlobRay> RaysWithViews(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views) {
  std::vector<BlobRay> out = rays;
  for (BlobRay& r : out) SetRayPose(views[r.view], &r);
  return out;
}

std::vector<BlobRay> BuildRays(const CameraIntrinsics& probe_camera, const std::vector<ProbeView>& views,
                               const session::ProbeBlobs& blobs, double centroid_sigma_px, int* probes_without_pose) {
  std::map<int, int> view_of_probe;
  for (std::size_t v = 0; v < views.size(); ++v) view_of_probe[views[v].probe_index] = static_cast<int>(v);
  int without_pose = 0;
  std::vector<BlobRay> rays;
  constexpr double kStepPx = 0.5;  // central differences: the model is smooth on this scale; error O(h²·b''')
  for (const session::ProbeBlobList& list : blobs.probes) {
    const auto it = view_of_probe.find(list.probe_index);
    if (it == view_of_probe.end()) {
      ++without_pose;
      continue;
    }
    const ProbeView& view = views[it->second];
    for (std::size_t k = 0; k < list.blobs.size(); ++k) {
      const session::ProbeBlob& blob = list.blobs[k];
      Eigen::Vector3d b, bx0, bx1, by0, by1;
      const std::string where = "probe " + std::to_string(list.probe_index) + " blob " + std::to_string(k) + " at (" +
                                std::to_string(blob.centroid_px.x()) + ", " + std::to_string(blob.centroid_px.y()) +
                                ")";
      if (!Unproject(probe_camera, blob.centroid_px, &b).ok() ||
          !Unproject(probe_camera, blob.centroid_px + Eigen::Vector2d(kStepPx, 0), &bx1).ok() ||
          !Unproject(probe_camera, blob.centroid_px - Eigen::Vector2d(kStepPx, 0), &bx0).ok() ||
          !Unproject(probe_camera, blob.centroid_px + Eigen::Vector2d(0, kStepPx), &by1).ok() ||
          !Unproject(probe_camera, blob.centroid_px - Eigen::Vector2d(0, kStepPx), &by0).ok()) {
        throw InputError(where + ": outside the probe camera's Kannala-Brandt domain (no ray lands there)");
      }
      BlobRay ray;
      ray.view = it->second;
      ray.probe_index = list.probe_index;
      ray.blob_index = static_cast<int>(k);
      ray.bearing_cam = b.normalized();
      ray.theta_rad = std::atan2(ray.bearing_cam.head<2>().norm(), ray.bearing_cam.z());
      Eigen::Matrix<double, 3, 2> j_px;
      j_px.col(0) = (bx1 - bx0) / (2 * kStepPx);
      j_px.col(1) = (by1 - by0) / (2 * kStepPx);
      ray.bearing_covariance_cam = centroid_sigma_px * centroid_sigma_px * j_px * j_px.transpose();
      SetRayPose(view, &ray);
      ray.centroid_px = blob.centroid_px;
      ray.brightness_sum = blob.brightness_sum;
      ray.saturated = blob.saturated;
      rays.push_back(ray);
    }
  }
  if (probes_without_pose != nullptr) *probes_without_pose = without_pose;
  return rays;
}

bool AngularResidual(const BlobRay& ray, const Eigen::Vector3d& x, Eigen::Vector2d* r) {
  const Eigen::Vector3d v = x - ray.origin;
  const double dv = ray.direction.dot(v);
  if (!(dv > 1e-9)) return false;
  *r = ray.basis.transpose() * v / dv;
  return true;
}

Eigen::Matrix2d RayCovarianceAt(const BlobRay& ray, const ProbeView& view, const Eigen::Vector3d& x) {
  const Eigen::Vector3d v = x - ray.origin;
  if (!(ray.direction.dot(v) > 1e-9)) return ray.covariance_fixed;
  const Eigen::Matrix<double, 2, 3> j_t = ResidualJacobian(ray, v);
  const Eigen::Matrix3d s_tt = view.covariance.bottomRightCorner<3, 3>();
  const Eigen::Matrix3d s_rt = view.covariance.topRightCorner<3, 3>();
  const Eigen::Matrix2d cross = ray.jacobian_rotation * s_rt * j_t.transpose();
  return ray.covariance_fixed + j_t * s_tt * j_t.transpose() + cross + cross.transpose();
}

double WhitenedSquaredDistance(const BlobRay& ray, const ProbeView& view, const Eigen::Vector3d& x,
                               double systematic_sigma_rad) {
  Eigen::Vector2d r;
  // Beyond ~6° the first-order covariance (∂r/∂v grows as 1/(d·v)²) no longer describes the ray: such a point is
  // never within the gate of a ray whose σ is a fraction of a degree.
  constexpr double kMaxLinearResidual = 0.1;
  if (!AngularResidual(ray, x, &r) || r.squaredNorm() > kMaxLinearResidual * kMaxLinearResidual)
    return std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d floor = systematic_sigma_rad * systematic_sigma_rad * Eigen::Matrix2d::Identity();
  const Eigen::LLT<Eigen::Matrix2d> llt(RayCovarianceAt(ray, view, x) + floor);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return r.dot(llt.solve(r));
}

bool WithinGateBound(const BlobRay& ray, const Eigen::Vector3d& x, double gate_sigma, double systematic_sigma_rad) {
  const Eigen::Vector3d v = x - ray.origin;
  const double dv = ray.direction.dot(v);
  if (!(dv > 1e-9)) return false;
  const Eigen::Vector2d r = ray.basis.transpose() * v / dv;
  const double bound = gate_sigma * (ray.sigma_fixed_rad + systematic_sigma_rad + ray.sigma_translation_m / dv);
  return r.squaredNorm() <= bound * bound;
}

bool WhiteningMatrix(const Eigen::Matrix2d& covariance, Eigen::Matrix2d* w) {
  const Eigen::LLT<Eigen::Matrix2d> llt(covariance);
  if (llt.info() != Eigen::Success || !(covariance.determinant() > 0)) return false;
  const Eigen::Matrix2d l = llt.matrixL();
  *w = l.inverse();
  return w->allFinite();
}

}  // namespace lightcap::lights
