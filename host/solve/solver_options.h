// Ceres option presets shared by host/calib, host/register and host/lights: the small dense problems (a point, a
// pose, a light, a fall-off fit) and the dense-SVD covariance of their solution. One place, so that two estimators
// that mean the same settings cannot drift apart.
//
//   ceres::Solve(solve::DenseSolverOptions(ceres::DENSE_QR, 50, {1e-12, 1e-10, 1e-12}), &problem, &summary);
//   ceres::Covariance cov(solve::DenseCovarianceOptions(solve::CovarianceRank::kFull));
#pragma once

#include <ceres/covariance.h>
#include <ceres/solver.h>

namespace lightcap::solve {

// Ceres' convergence tests (Solver::Options): relative cost change, max-norm of the projected gradient, relative
// step size.
struct Tolerances {
  double function = 1e-6;
  double gradient = 1e-10;
  double parameter = 1e-8;
};

// A small problem solved by `linear_solver` on one thread within max_iterations, with Ceres' logging off (the
// caller reports the Summary).
ceres::Solver::Options DenseSolverOptions(ceres::LinearSolverType linear_solver, int max_iterations,
                                          const Tolerances& tolerances);

// How a dense-SVD covariance treats a nearly rank-deficient problem (reciprocal condition number below 1e-14):
// kFull fails (Covariance::Compute returns false: the estimate is not determined), kPseudoInverse drops those
// directions and returns the Moore–Penrose pseudo-inverse of the rest.
enum class CovarianceRank { kFull, kPseudoInverse };

ceres::Covariance::Options DenseCovarianceOptions(CovarianceRank rank);

}  // namespace lightcap::solve
