#include "host/solve/solver_options.h"

namespace lightcap::solve {

ceres::Solver::Options DenseSolverOptions(ceres::LinearSolverType linear_solver, int max_iterations,
                                          const Tolerances& tolerances) {
  ceres::Solver::Options s;
  s.linear_solver_type = linear_solver;
  s.max_num_iterations = max_iterations;
  s.function_tolerance = tolerances.function;
  s.gradient_tolerance = tolerances.gradient;
  s.parameter_tolerance = tolerances.parameter;
  s.num_threads = 1;
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  return s;
}

ceres::Covariance::Options DenseCovarianceOptions(CovarianceRank rank) {
  ceres::Covariance::Options c;
  c.algorithm_type = ceres::DENSE_SVD;
  c.null_space_rank = rank == CovarianceRank::kFull ? 0 : -1;
  c.min_reciprocal_condition_number = 1e-14;
  return c;
}

}  // namespace lightcap::solve
