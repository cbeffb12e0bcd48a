// Runtime choice of camera model (one std::variant, visited once) and a camera's intrinsics.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/camera/kannala_brandt.h"
#include "common/camera/pinhole_brown_conrady.h"
#include "common/camera/pinhole_rational.h"
#include "common/camera/unproject_status.h"

namespace lightcap {

// The camera models lightcap knows. Each alternative is a stateless struct of static functions.
using CameraModel = std::variant<PinholeBrownConrady, KannalaBrandt, PinholeRational>;

// "pinhole_brown_conrady" / "kannala_brandt" / "pinhole_rational" → model; nullopt for an unknown name.
std::optional<CameraModel> CameraModelFromName(std::string_view name);
std::string_view CameraModelName(const CameraModel& model);
int CameraModelNumParams(const CameraModel& model);
// "pinhole_brown_conrady, kannala_brandt, pinhole_rational": for error messages.
std::string KnownCameraModelNames();

// Intrinsics of one camera: model, image size in pixels and the model's parameters in its documented order.
struct CameraIntrinsics {
  CameraModel model = PinholeBrownConrady{};
  int width = 0;               // pixels
  int height = 0;              // pixels
  std::vector<double> params;  // CameraModelNumParams(model) values
};

// True when the intrinsics can be used: params.size() == CameraModelNumParams(model), every parameter finite,
// fx > 0 and fy > 0, width > 0 and height > 0. Otherwise false and *why (if not null) says what is wrong in
// one line, e.g. "kannala_brandt expects 8 params (fx fy cx cy k1 k2 k3 k4), got 5"; callers that read a file
// add the file and field (InputError).
bool ValidateIntrinsics(const CameraIntrinsics& camera, std::string* why);

// The same lens on a sensor read out `factor` times smaller (binning, a preview size): width and height divided,
// fx, fy divided, pixel centres kept (c' = (c + 0.5)/factor − 0.5); the distortion terms act on normalised
// coordinates and stay. Every model keeps fx fy cx cy first. factor ≥ 1.
CameraIntrinsics DownscaledIntrinsics(const CameraIntrinsics& camera, int factor);

// Projects p_cam (camera frame) to a pixel with the camera's model (one std::visit); nullopt outside the
// model's domain (see the model's header) or when params has the wrong size.
std::optional<Eigen::Vector2d> Project(const CameraIntrinsics& camera, const Eigen::Vector3d& p_cam);

// Pixel → unit bearing in the camera frame with the camera's model (one std::visit). Check the status
// (UnprojectStatus::ok()) before using *bearing; kInvalidArgument when params has the wrong size.
UnprojectStatus Unproject(const CameraIntrinsics& camera, const Eigen::Vector2d& uv, Eigen::Vector3d* bearing,
                          const UnprojectOptions& options = {});

}  // namespace lightcap
