// Silhouette-centroid offsets of the rig's marker spheres (host/register/sphere_centroid.h).
#include "host/register/sphere_centroid.h"

#include <limits>
#include <map>
#include <optional>

#include "common/camera/camera_model.h"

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
  std::vector<int> marker_of(obs.size(), -1);
  for (const AssignedObservation& a : estimate.used) marker_of[static_cast<std::size_t>(a.observation)] = a.marker;
  // The rest (rejected as outliers at the previous pose, or not assigned): the marker of their colour nearest to
  // them at that pose, so that an observation rejected only because its offset was not yet modelled gets its
  // offset too and can be accepted at the next pass.
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (marker_of[i] >= 0) continue;
    const WitnessCamera& cam = cams[static_cast<std::size_t>(obs[i].camera)];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t m = 0; m < rig.markers.size(); ++m) {
      if (rig.markers[m].color_class != obs[i].color_class) continue;
      const std::optional<Eigen::Vector2d> uv =
          Project(cam.intrinsics, cam.T_world_cam.Inverse() * (estimate.T_world_rig * rig.markers[m].position_rig_m));
      if (uv && (*uv - obs[i].uv_px).norm() < best) best = (*uv - obs[i].uv_px).norm(), marker_of[i] = static_cast<int>(m);
    }
  }
  // δ depends on the camera, the marker and the pose only: one sphere image per (camera, marker) serves every frame.
  std::map<std::pair<int, int>, Eigen::Vector2d> offset_of;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (marker_of[i] < 0) continue;
    const auto [it, fresh] = offset_of.try_emplace({obs[i].camera, marker_of[i]});
    if (fresh) {
      const WitnessCamera& cam = cams[static_cast<std::size_t>(obs[i].camera)];
      it->second = SphereCentroidOffset(rig, marker_of[i], cam, estimate.T_world_rig);
    }
    offsets[i] = it->second;
    out[i].uv_px -= offsets[i];
  }
  if (offset_of_obs != nullptr) *offset_of_obs = std::move(offsets);
  return out;
}

}  // namespace lightcap::reg
