// Solving on a still capture window (host/register/rig_registration.cc, docs/registration.md "Method" 5–6): the rig
// and the witnesses are fixed over the window, so every detection of marker m in camera c has the same projection π
// and Σᵢ ‖(π − uᵢ)/σᵢ‖² = ‖(π − ū)/σ̄‖² + const. The detections of one (camera, marker) collapse to one observation
// with the same optimum and curvature, and the small solvers here work on those, at a cost independent of the
// number of frames.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <map>
#include <utility>
#include <vector>

#include "common/geometry/rigid3.h"
#include "host/register/rig_costs.h"
#include "host/register/rig_registration.h"
#include "host/solve/pose_manifold.h"

namespace ceres {
class LossFunction;
}

namespace lightcap::reg {

// T ⊞ (ω, υ) = (R·Exp(ω), t + υ) and T2 ⊟ T1 = (Log(R1ᵀR2), t2 − t1): the rig pose's tangent (ω in the rig frame,
// υ in the world), as RigPoseEstimate::covariance.
Rigid3d PlusPose(const Rigid3d& T, const Eigen::Matrix<double, 6, 1>& d);
Eigen::Matrix<double, 6, 1> MinusPose(const Rigid3d& T2, const Rigid3d& T1);

// The detections `detections` (indices into obs, one camera and marker, at least one) collapsed to one observation:
// the inverse-variance weighted mean centroid ū with σ̄ = (Σ 1/σᵢ²)^(−½); the other fields of the first.
MarkerObservation MeanObservation(const std::vector<MarkerObservation>& obs, const std::vector<int>& detections);

// Huber on a collapsed observation of n detections that equals Huber(δ) on each of n identical residuals:
// ρ_{δ√n}(z²) with z the mean's whitened residual is n·ρ_δ(z²/n). Owned by the problem it is added to.
ceres::LossFunction* CollapsedHuber(double delta, std::size_t n);

// One (camera, marker)'s linearisation at the window's rig pose, for σ = 1, shared by its detections.
struct MarkerLinearisation {
  Linearised unit;    // the projection (pixels) in place of the residual; Jacobians for σ = 1
  double weight = 0;  // Σ 1/σᵢ² of the detections used
  bool ok = false;
};

// The rig pose on a subset of observations (the motion check's window halves) by one Gauss–Newton step from the
// window's optimum T, at which `at_T` holds every (camera, marker)'s linearisation (the subset's optimum is within
// its noise of T, where the problem is linear to ≪ 1 %). Per (camera, marker) of the subset: W = Σ 1/σᵢ² and
// Σ uᵢ/σᵢ² of its detections; with the σ = 1 Jacobian J₁ of the one projection π, Σᵢ JᵢᵀJᵢ = W·J₁ᵀJ₁ and
// Σᵢ Jᵢᵀrᵢ = J₁ᵀ(W·π − Σ uᵢ/σᵢ²). Returns false when the subset does not constrain the pose; *cov is the
// measurement-only covariance.
bool RefineOnSubset(const std::map<std::pair<int, int>, MarkerLinearisation>& at_T,
                    const std::vector<MarkerObservation>& obs, const std::vector<AssignedObservation>& subset,
                    Rigid3d* T, Eigen::Matrix<double, 6, 6>* cov);

// Gauss–Newton on the whitened reprojection errors of a world point seen in (camera, collapsed observation) pairs,
// witnesses fixed, from the linear triangulation *X: a few iterations reach the optimum (the problem is nearly
// linear at these distances); a step that does not lower the cost is halved, and *X is left as it was when no step
// helps.
void RefinePoint(const std::vector<std::pair<int, MarkerObservation>>& observations,
                 const std::vector<WitnessCamera>& cams, const std::vector<solve::PoseBlock>& poses,
                 Eigen::Vector3d* X);

}  // namespace lightcap::reg
