// Hand-eye calibration's board poses (internal to host/register, hand_eye.cc and hand_eye_input.cc): the pattern's
// pose in one camera by PnP on undistorted bearings, and the circle grid's centroid correction through the probe's
// camera model (docs/registration.md "Hand-eye accuracy").
#pragma once

#include <Eigen/Core>

#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"

namespace lightcap::host {

// T_cam_pattern from pattern points (object, pattern frame) seen at uv by PnP on undistorted bearings (valid for any
// model while the points lie in front of the camera, z > 0): IPPE for the planar board. false when fewer than 4
// points unproject in front.
bool PatternPnP(const CameraIntrinsics& camera, const std::vector<Eigen::Vector3d>& object,
                const std::vector<Eigen::Vector2d>& uv, Rigid3d* T_cam_pattern);

// A circle detector finds the centroid of each circle's image, which is not the image of its centre (perspective
// and distortion): the difference, predicted at the board pose that the points themselves give (fisheye PnP), is
// subtracted, twice (the pose from the biased points is off by a fraction of the bias; a second pass takes the
// remainder to second order). Returns false (points unchanged) when no pose is found.
bool CorrectCircleCentroids(const CameraIntrinsics& camera, const CalibrationPattern& pattern,
                            const std::vector<int>& point_ids, std::vector<Eigen::Vector2d>* uv);

}  // namespace lightcap::host
