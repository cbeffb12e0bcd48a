// Frame conventions of the export formats (docs/exports.md "Frames and units").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lightcap::exporter {

// glTF is y up: p_gltf = C·p_world, C = [[1, 0, 0], [0, 0, 1], [0, −1, 0]] (−90° about x).
inline Eigen::Matrix3d GltfFromWorld() {
  Eigen::Matrix3d c;
  c << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return c;
}

// The rotation of a light whose local −Z is `axis` (unit, in the frame the rotation lives in): the shortest
// rotation taking (0, 0, −1) onto it (roll is meaningless for a rotationally symmetric light).
inline Eigen::Quaterniond LightRotation(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(0, 0, -1), axis.normalized()).normalized();
}

// An OpenCV camera rotation (x right, y down, z forward) as a graphics camera's (x right, y up, looks −Z).
inline Eigen::Matrix3d GraphicsCameraRotation(const Eigen::Matrix3d& R_world_cam) {
  return R_world_cam * Eigen::Vector3d(1, -1, -1).asDiagonal();
}

}  // namespace lightcap::exporter
