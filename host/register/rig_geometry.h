// Geometry of registration (host/register/rig_registration.cc): rays, their intersection, rigid fits of point
// sets, collinearity. Plain Eigen, no Ceres.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "common/geometry/rigid3.h"

namespace lightcap::reg {

// Least-squares point closest to rays (o_i, d_i), d_i unit: Σ (I − d dᵀ)(X − o) = 0. False when the rays are
// (nearly) parallel.
bool IntersectRays(const std::vector<Eigen::Vector3d>& origins, const std::vector<Eigen::Vector3d>& dirs,
                   Eigen::Vector3d* X);

// Distance of X from the ray (o, d), d unit; *depth = the signed distance of X's foot along d.
double RayDistance(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& X, double* depth);

// Rigid (no scale) Umeyama fit dst ≈ T·src; max residual in *max_residual, each point's in *residuals (optional).
bool FitRigid(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, Rigid3d* T,
              double* max_residual, std::vector<double>* residuals = nullptr);

// Largest distance of the points from their best-fit line.
double LineDeviation(const std::vector<Eigen::Vector3d>& pts);

}  // namespace lightcap::reg
