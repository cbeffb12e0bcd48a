// Camera model names and runtime dispatch.
#include "common/camera/camera_model.h"

namespace lightcap {

std::optional<CameraModel> CameraModelFromName(std::string_view name) {
  if (name == PinholeBrownConrady::kName) return PinholeBrownConrady{};
  if (name == KannalaBrandt::kName) return KannalaBrandt{};
  return std::nullopt;
}

std::string_view CameraModelName(const CameraModel& model) {
  return std::visit([](const auto& m) -> std::string_view { return std::decay_t<decltype(m)>::kName; }, model);
}

int CameraModelNumParams(const CameraModel& model) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kNumParams; }, model);
}

std::string KnownCameraModelNames() {
  return std::string(PinholeBrownConrady::kName) + ", " + KannalaBrandt::kName;
}

}  // namespace lightcap
