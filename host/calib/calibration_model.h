// The camera models calibration estimates: common/'s two (CameraModel) plus OpenCV's rational pinhole model.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "common/camera/camera_model.h"
#include "host/calib/pinhole_rational.h"

namespace lightcap::calib {

// One std::variant, visited once per use (STYLE): each alternative has kName, kNumParams and a templated Project.
using CalibrationModel = std::variant<PinholeBrownConrady, KannalaBrandt, PinholeRational>;

std::string_view ModelName(const CalibrationModel& model);
int ModelNumParams(const CalibrationModel& model);
bool IsFisheye(const CalibrationModel& model);
// "pinhole_brown_conrady" (or "pinhole"), "kannala_brandt" (or "fisheye"), "pinhole_rational"; nullopt otherwise.
std::optional<CalibrationModel> ModelFromName(std::string_view name);
// "pinhole, pinhole_rational, fisheye": for messages.
std::string KnownModelNames();

CalibrationModel FromCameraModel(const CameraModel& model);
// common/'s model for `params` of `model`: the same model, or for pinhole_rational with k4 = k5 = k6 = 0 the
// pinhole one (params shortened to 9). nullopt when the rational terms are not zero (no common/ model holds them).
std::optional<CameraIntrinsics> ToCameraIntrinsics(const CalibrationModel& model, int width, int height,
                                                   const std::vector<double>& params);

// Pixel of p_cam (camera frame) with the model's Project; false outside its domain.
bool ProjectPoint(const CalibrationModel& model, const double* params, const Eigen::Vector3d& p_cam,
                  Eigen::Vector2d* uv);

}  // namespace lightcap::calib
