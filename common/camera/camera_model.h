// Runtime choice of camera model (one std::variant, visited once) and a camera's intrinsics.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/camera/kannala_brandt.h"
#include "common/camera/pinhole_brown_conrady.h"

namespace lightcap {

// The camera models lightcap knows. Each alternative is a stateless struct of static functions.
using CameraModel = std::variant<PinholeBrownConrady, KannalaBrandt>;

// "pinhole_brown_conrady" / "kannala_brandt" → model; nullopt for an unknown name.
std::optional<CameraModel> CameraModelFromName(std::string_view name);
std::string_view CameraModelName(const CameraModel& model);
int CameraModelNumParams(const CameraModel& model);
// "pinhole_brown_conrady, kannala_brandt": for error messages.
std::string KnownCameraModelNames();

// Intrinsics of one camera: model, image size in pixels and the model's parameters in its documented order.
struct CameraIntrinsics {
  CameraModel model = PinholeBrownConrady{};
  int width = 0;   // pixels
  int height = 0;  // pixels
  std::vector<double> params;  // CameraModelNumParams(model) values
};

}  // namespace lightcap
