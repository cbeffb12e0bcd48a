// Triangulation of one light: linear least squares on the rays, Ceres on the whitened angular residuals.
#include "host/lights/light_triangulation.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "host/solve/solver_options.h"

namespace lightcap::lights {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// r_w = W·(e1·v, e2·v)/(d·v), v = X − P (probe_rays.h), 2 residuals in σ units.
struct WhitenedAngularCost {
  WhitenedAngularCost(const BlobRay& ray, const Eigen::Matrix2d& w) : ray_(ray), w_(w) {}
  template <typename T>
  bool operator()(const T* x, T* residual) const {
    const T v[3] = {x[0] - ray_.origin.x(), x[1] - ray_.origin.y(), x[2] - ray_.origin.z()};
    const T dv = v[0] * ray_.direction.x() + v[1] * ray_.direction.y() + v[2] * ray_.direction.z();
    if (!(dv > T(1e-9))) return false;  // behind the probe: the step is refused, never zeroed
    T r[2];
    for (int k = 0; k < 2; ++k) {
      r[k] = (v[0] * ray_.basis(0, k) + v[1] * ray_.basis(1, k) + v[2] * ray_.basis(2, k)) / dv;
    }
    residual[0] = w_(0, 0) * r[0] + w_(0, 1) * r[1];
    residual[1] = w_(1, 0) * r[0] + w_(1, 1) * r[1];
    return true;
  }
  static ceres::CostFunction* Create(const BlobRay& ray, const Eigen::Matrix2d& w) {
    return new ceres::AutoDiffCostFunction<WhitenedAngularCost, 2, 3>(new WhitenedAngularCost(ray, w));
  }
  const BlobRay ray_;
  const Eigen::Matrix2d w_;
};

double MaxRayAngleRad(const std::vector<BlobRay>& rays, const std::vector<int>& members) {
  double best = 0.0;
  for (std::size_t a = 0; a < members.size(); ++a)
    for (std::size_t b = a + 1; b < members.size(); ++b) {
      const Eigen::Vector3d& da = rays[members[a]].direction;
      const Eigen::Vector3d& db = rays[members[b]].direction;
      best = std::max(best, std::atan2(da.cross(db).norm(), da.dot(db)));
    }
  return best;
}

// One Ceres solve of X over `members` with whitening at x0; false when a whitening or the solve fails.
bool Refine(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views, const std::vector<int>& members,
            Eigen::Vector3d* x, Eigen::Matrix3d* covariance, bool with_covariance) {
  ceres::Problem problem;
  double p[3] = {x->x(), x->y(), x->z()};
  for (int i : members) {
    Eigen::Matrix2d w;
    if (!WhiteningMatrix(RayCovarianceAt(rays[i], views[rays[i].view], *x), &w)) return false;
    problem.AddResidualBlock(WhitenedAngularCost::Create(rays[i], w), nullptr, p);
  }
  const ceres::Solver::Options options = solve::DenseSolverOptions(ceres::DENSE_QR, 50, {1e-12, 1e-10, 1e-12});
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  *x = Eigen::Vector3d(p[0], p[1], p[2]);
  if (!with_covariance) return x->allFinite();
  ceres::Covariance cov(solve::DenseCovarianceOptions(solve::CovarianceRank::kFull));
  const std::vector<std::pair<const double*, const double*>> blocks = {{p, p}};
  if (!cov.Compute(blocks, &problem)) return false;
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> c;
  cov.GetCovarianceBlock(p, p, c.data());
  *covariance = c;
  return x->allFinite() && covariance->allFinite();
}

}  // namespace

bool TriangulationOptions::Check(std::string* why) const {
  auto fail = [&](const char* what) {
    if (why) *why = what;
    return false;
  };
  if (!(gate_sigma > 0) || !std::isfinite(gate_sigma)) return fail("gate_sigma must be > 0");
  if (!(min_triangulation_angle_deg >= 0) || !(min_triangulation_angle_deg < 90))
    return fail("min_triangulation_angle_deg must be in [0, 90)");
  if (!(min_distance_m >= 0) || !std::isfinite(min_distance_m)) return fail("min_distance_m must be >= 0");
  if (!(systematic_sigma_rad >= 0) || !std::isfinite(systematic_sigma_rad))
    return fail("systematic_sigma_rad must be >= 0");
  return true;
}

bool LinearTriangulation(const std::vector<BlobRay>& rays, const std::vector<int>& members, Eigen::Vector3d* x) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int i : members) {
    const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() - rays[i].direction * rays[i].direction.transpose();
    a += m;
    b += m * rays[i].origin;
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(a);
  if (ldlt.info() != Eigen::Success) return false;
  *x = ldlt.solve(b);
  return x->allFinite() && (a * *x - b).norm() <= 1e-6 * (1.0 + b.norm());
}

TriangulationResult TriangulateLight(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views,
                                     const std::vector<int>& members, const TriangulationOptions& options) {
  TriangulationResult t;
  t.rays = members;
  const double gate2 = options.gate_sigma * options.gate_sigma;
  constexpr int kRounds = 6;
  for (int round = 0; round < kRounds; ++round) {
    if (t.rays.size() < 2) {
      t.problem = "seen by fewer than 2 probes";
      return t;
    }
    t.max_ray_angle_deg = MaxRayAngleRad(rays, t.rays) / kDegToRad;
    if (t.max_ray_angle_deg < options.min_triangulation_angle_deg) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "rays nearly parallel (largest angle %.2f deg < %.2f deg): position undetermined",
                    t.max_ray_angle_deg, options.min_triangulation_angle_deg);
      t.problem = buf;
      return t;
    }
    if (!LinearTriangulation(rays, t.rays, &t.position_m)) {
      t.problem = "linear triangulation is singular";
      return t;
    }
    if (options.refine) {
      // Whitening at the linear point, then again at the refined one (the pose translation term depends on X).
      if (!Refine(rays, views, t.rays, &t.position_m, &t.covariance, false) ||
          !Refine(rays, views, t.rays, &t.position_m, &t.covariance, true)) {
        t.problem = "refinement failed (rank-deficient covariance or a light behind a probe)";
        return t;
      }
    }
    // Drop the rays beyond the gate: the worst alone when it is far out (one outlier can pull the others past the
    // gate), else all of them; then solve again.
    std::vector<double> d2(t.rays.size());
    int worst = -1;
    for (std::size_t k = 0; k < t.rays.size(); ++k) {
      d2[k] = WhitenedSquaredDistance(rays[t.rays[k]], views[rays[t.rays[k]].view], t.position_m,
                                      options.systematic_sigma_rad);
      if (d2[k] > gate2 && (worst < 0 || d2[k] > d2[worst])) worst = static_cast<int>(k);
    }
    if (worst < 0) break;
    if (round == kRounds - 1) {
      t.problem = "rays do not meet: rays beyond the gate after " + std::to_string(kRounds) + " rounds";
      return t;
    }
    std::vector<int> keep;
    for (std::size_t k = 0; k < t.rays.size(); ++k) {
      const bool drop = d2[worst] > 4 * gate2 ? static_cast<int>(k) == worst : d2[k] > gate2;
      (drop ? t.rejected : keep).push_back(t.rays[k]);
    }
    t.rays = std::move(keep);
  }
  double chi2 = 0, ss = 0;
  for (int i : t.rays) {
    Eigen::Vector2d r;
    if (!AngularResidual(rays[i], t.position_m, &r) ||
        (rays[i].origin - t.position_m).norm() < options.min_distance_m) {
      t.problem = "the light lies behind or at a probe";
      return t;
    }
    chi2 += WhitenedSquaredDistance(rays[i], views[rays[i].view], t.position_m);
    ss += r.squaredNorm();
    t.max_miss_deg = std::max(t.max_miss_deg, r.norm() / kDegToRad);
  }
  t.chi2 = chi2;
  t.dof = 2 * static_cast<int>(t.rays.size()) - 3;
  t.rms_deg = std::sqrt(ss / t.rays.size()) / kDegToRad;
  t.ok = t.position_m.allFinite() && t.covariance.allFinite();
  if (!t.ok) t.problem = "non-finite solution";
  return t;
}

}  // namespace lightcap::lights
