// Silhouette-centroid offsets of the rig's marker spheres (host/register/sphere_centroid.h).
#include "host/register/sphere_centroid.h"

#include <optional>

#include "common/camera/sphere_image.h"

namespace lightcap::reg {

Eigen::Vector2d SphereCentroidOffset(const Rig& rig, int marker, const WitnessCamera& cam, const Rigid3d& T_world_rig) {
  const RigMarker& m = rig.markers[static_cast<std::size_t>(marker)];
  const Eigen::Vector3d c_cam = cam.T_world_cam.Inverse() * (T_world_rig * m.position_rig_m);
  const std::optional<SphereImage> image = ProjectSphere(cam.intrinsics, c_cam, 0.5 * m.diameter_m, 128);
  if (!image) return Eigen::Vector2d::Zero();
  return image->centroid_px - image->centre_px;
}

std::vector<MarkerObservation> CorrectSphereCentroids(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                                      const std::vector<MarkerObservation>& obs,
                                                      const RigPoseEstimate& estimate,
                                                      std::vector<Eigen::Vector2d>* offset_of_obs) {
  std::vector<MarkerObservation> out = obs;
  std::vector<Eigen::Vector2d> offsets(obs.size(), Eigen::Vector2d::Zero());
  for (const AssignedObservation& a : estimate.used) {
    const std::size_t i = static_cast<std::size_t>(a.observation);
    const WitnessCamera& cam = cams[static_cast<std::size_t>(obs[i].camera)];
    offsets[i] = SphereCentroidOffset(rig, a.marker, cam, estimate.T_world_rig);
    out[i].uv_px -= offsets[i];
  }
  if (offset_of_obs != nullptr) *offset_of_obs = std::move(offsets);
  return out;
}

}  // namespace lightcap::reg
