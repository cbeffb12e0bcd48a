// Solving on a still capture window: see still_window.h.
#include "host/register/still_window.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/geometry/rotation.h"

namespace lightcap::reg {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Rigid3d PlusPose(const Rigid3d& T, const Vec6& d) {
  return Rigid3d(T.rotation * AngleAxisToQuaternion(d.head<3>()), T.translation + d.tail<3>());
}

Vec6 MinusPose(const Rigid3d& T2, const Rigid3d& T1) {
  Vec6 d;
  d.head<3>() = QuaternionToAngleAxis(T1.rotation.conjugate() * T2.rotation);
  d.tail<3>() = T2.translation - T1.translation;
  return d;
}

MarkerObservation MeanObservation(const std::vector<MarkerObservation>& obs, const std::vector<int>& detections) {
  MarkerObservation m = obs[detections.front()];
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double w_sum = 0;
  for (int i : detections) {
    const double w = 1.0 / (obs[i].sigma_px * obs[i].sigma_px);
    sum += w * obs[i].uv_px;
    w_sum += w;
  }
  m.uv_px = sum / w_sum;
  m.sigma_px = 1.0 / std::sqrt(w_sum);
  return m;
}

ceres::LossFunction* CollapsedHuber(double delta, std::size_t n) {
  return new ceres::HuberLoss(delta * std::sqrt(static_cast<double>(n)));
}

bool RefineOnSubset(const std::map<std::pair<int, int>, MarkerLinearisation>& at_T,
                    const std::vector<MarkerObservation>& obs, const std::vector<AssignedObservation>& subset,
                    Rigid3d* T, Mat6* cov) {
  struct Sums {
    double w = 0;
    Eigen::Vector2d wu = Eigen::Vector2d::Zero();
  };
  std::map<std::pair<int, int>, Sums> sums;
  for (const AssignedObservation& a : subset) {
    const MarkerObservation& o = obs[a.observation];
    Sums& g = sums[{o.camera, a.marker}];
    const double w = 1.0 / (o.sigma_px * o.sigma_px);
    g.w += w;
    g.wu += w * o.uv_px;
  }
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  for (const auto& [key, s] : sums) {
    const auto it = at_T.find(key);
    if (it == at_T.end() || !it->second.ok) continue;
    const Linearised& l = it->second.unit;
    H += s.w * l.J_rig.transpose() * l.J_rig;
    g += l.J_rig.transpose() * (s.w * l.r - s.wu);
  }
  Eigen::SelfAdjointEigenSolver<Mat6> es(H);
  if (!(es.eigenvalues()(0) > 1e-12 * std::max(1.0, es.eigenvalues()(5)))) return false;
  const Vec6 step = -H.ldlt().solve(g);
  if (!step.allFinite()) return false;
  *T = PlusPose(*T, step);
  *cov = H.inverse();
  return cov->allFinite();
}

void RefinePoint(const std::vector<std::pair<int, MarkerObservation>>& observations,
                 const std::vector<WitnessCamera>& cams, const std::vector<solve::PoseBlock>& poses,
                 Eigen::Vector3d* X) {
  // The cost at p and its normal equations (H = Σ JᵀJ, g = Σ Jᵀr); infinite when a camera cannot project p.
  auto cost = [&](const Eigen::Vector3d& p, Eigen::Matrix3d* H, Eigen::Vector3d* g) {
    double c = 0;
    H->setZero();
    g->setZero();
    for (const auto& [cam, o] : observations) {
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, 3> J;
      if (!LinearisePoint(o, cams[cam], poses[cam], p, &r, &J)) return std::numeric_limits<double>::infinity();
      c += r.squaredNorm();
      *H += J.transpose() * J;
      *g += J.transpose() * r;
    }
    return c;
  };
  Eigen::Matrix3d H, H_trial;
  Eigen::Vector3d g, g_trial;
  double c = cost(*X, &H, &g);
  for (int iter = 0; iter < 10 && std::isfinite(c); ++iter) {
    Eigen::Vector3d step = -H.ldlt().solve(g);
    if (!step.allFinite()) return;
    bool accepted = false;
    for (int halving = 0; halving < 4; ++halving) {
      const double c_trial = cost(*X + step, &H_trial, &g_trial);  // the next iteration's normal equations
      if (c_trial <= c) {
        accepted = true;
        c = c_trial;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) return;
    *X += step;
    H = H_trial;
    g = g_trial;
    if (step.norm() < 1e-7) return;  // at the optimum to 0.1 µm, ≪ the marker σ (≥ 50 µm)
  }
}

}  // namespace lightcap::reg
