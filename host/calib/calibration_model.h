// The camera models calibration estimates: common/camera's (CameraModel), with the names the CLI accepts.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "common/camera/camera_model.h"

namespace lightcap::calib {

// common/camera's std::variant, visited once per use (STYLE): each alternative has kName, kNumParams and a
// templated Project.
using CalibrationModel = CameraModel;

std::string_view ModelName(const CalibrationModel& model);
int ModelNumParams(const CalibrationModel& model);
bool IsFisheye(const CalibrationModel& model);
// "pinhole_brown_conrady" (or "pinhole"), "kannala_brandt" (or "fisheye"), "pinhole_rational"; nullopt otherwise.
std::optional<CalibrationModel> ModelFromName(std::string_view name);
// "pinhole, pinhole_rational, fisheye": for messages.
std::string KnownModelNames();

CalibrationModel FromCameraModel(const CameraModel& model);
// The intrinsics of `params` of `model` (the estimate's vector, in the model's order).
CameraIntrinsics ToCameraIntrinsics(const CalibrationModel& model, int width, int height,
                                    const std::vector<double>& params);

// Pixel of p_cam (camera frame) with the model's Project; false outside its domain.
bool ProjectPoint(const CalibrationModel& model, const double* params, const Eigen::Vector3d& p_cam,
                  Eigen::Vector2d* uv);

}  // namespace lightcap::calib
