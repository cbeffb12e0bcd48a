// The sphere's image in registration (docs/registration.md "Sphere model"): a unit reports the centroid of a marker
// sphere's silhouette (docs/edge.md), which lies outwards of the projection of the sphere's centre by up to ~0.2 px
// near the image's edge (perspective, distortion). Registration and hand-eye predict the silhouette centroid of a
// sphere of the marker's diameter (common/camera/sphere_image.h) instead of the centre's projection.
//
// The offset δ = silhouette centroid − projected centre changes with the rig pose by a small fraction of itself
// over the pose's uncertainty (δ ∝ α² at angular radius α), so it is evaluated at an estimate of the pose and
// subtracted from the observation (as hand-eye's CorrectCircleCentroids does for circle centres): the cost then
// compares the centre's projection with observation − δ, i.e. the predicted silhouette centroid with the
// observation.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"
#include "host/register/rig_registration.h"

namespace lightcap::reg {

// δ (pixels) of rig marker `marker` at rig pose T_world_rig in witness `cam`; zero when the sphere does not project
// (the registration's own domain check reports such observations).
Eigen::Vector2d SphereCentroidOffset(const Rig& rig, int marker, const WitnessCamera& cam, const Rigid3d& T_world_rig);

// `obs` with every observation moved by −δ at estimate.T_world_rig: of the marker `estimate.used` assigns it to, else
// of the marker of its colour whose centre projects nearest to it (an observation rejected at that pose gets its
// offset too); *offset_of_obs (if not null) gets δ per input observation (zero where no marker projects).
std::vector<MarkerObservation> CorrectSphereCentroids(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                                      const std::vector<MarkerObservation>& obs,
                                                      const RigPoseEstimate& estimate,
                                                      std::vector<Eigen::Vector2d>* offset_of_obs);

}  // namespace lightcap::reg
