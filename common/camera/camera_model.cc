// Camera model names, intrinsics validation and the runtime Project / Unproject dispatch (one std::visit each).
#include "common/camera/camera_model.h"

#include <cmath>
#include <limits>
#include <tuple>

namespace lightcap {

std::optional<CameraModel> CameraModelFromName(std::string_view name) {
  if (name == PinholeBrownConrady::kName) return PinholeBrownConrady{};
  if (name == KannalaBrandt::kName) return KannalaBrandt{};
  if (name == PinholeRational::kName) return PinholeRational{};
  return std::nullopt;
}

std::string_view CameraModelName(const CameraModel& model) {
  return std::visit([](const auto& m) -> std::string_view { return std::decay_t<decltype(m)>::kName; }, model);
}

int CameraModelNumParams(const CameraModel& model) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kNumParams; }, model);
}

std::string KnownCameraModelNames() {
  return std::string(PinholeBrownConrady::kName) + ", " + KannalaBrandt::kName + ", " + PinholeRational::kName;
}

bool ValidateIntrinsics(const CameraIntrinsics& camera, std::string* why) {
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  const auto [name, num_params, order] = std::visit(
      [](const auto& m) {
        using Model = std::decay_t<decltype(m)>;
        return std::tuple<std::string, int, std::string>(Model::kName, Model::kNumParams, Model::kParamOrder);
      },
      camera.model);
  if (static_cast<int>(camera.params.size()) != num_params) {
    return fail(name + " expects " + std::to_string(num_params) + " params (" + order + "), got " +
                std::to_string(camera.params.size()));
  }
  for (size_t i = 0; i < camera.params.size(); ++i) {
    if (!std::isfinite(camera.params[i])) return fail(name + " param " + std::to_string(i) + " is not finite");
  }
  if (!(camera.params[0] > 0) || !(camera.params[1] > 0)) {
    return fail(name + " focal lengths must be > 0 pixels, got fx=" + std::to_string(camera.params[0]) +
                " fy=" + std::to_string(camera.params[1]));
  }
  if (camera.width <= 0 || camera.height <= 0) {
    return fail("image size must be > 0 pixels, got " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height));
  }
  return true;
}

std::optional<Eigen::Vector2d> Project(const CameraIntrinsics& camera, const Eigen::Vector3d& p_cam) {
  return std::visit(
      [&camera, &p_cam](const auto& m) -> std::optional<Eigen::Vector2d> {
        using Model = std::decay_t<decltype(m)>;
        if (static_cast<int>(camera.params.size()) != Model::kNumParams) return std::nullopt;
        Eigen::Vector2d uv;
        if (!Model::Project(camera.params.data(), p_cam.data(), uv.data())) return std::nullopt;
        return uv;
      },
      camera.model);
}

UnprojectStatus Unproject(const CameraIntrinsics& camera, const Eigen::Vector2d& uv, Eigen::Vector3d* bearing,
                          const UnprojectOptions& options) {
  return std::visit(
      [&](const auto& m) -> UnprojectStatus {
        using Model = std::decay_t<decltype(m)>;
        if (static_cast<int>(camera.params.size()) != Model::kNumParams) {
          return NoBearing(UnprojectCode::kInvalidArgument, bearing->data());
        }
        return Model::Unproject(camera.params.data(), uv.data(), bearing->data(), options);
      },
      camera.model);
}

CameraIntrinsics DownscaledIntrinsics(const CameraIntrinsics& camera, int factor) {
  CameraIntrinsics c = camera;
  const double f = static_cast<double>(factor);
  c.width = camera.width / factor;
  c.height = camera.height / factor;
  if (c.params.size() >= 4) {
    c.params[0] /= f;
    c.params[1] /= f;
    c.params[2] = (camera.params[2] + 0.5) / f - 0.5;
    c.params[3] = (camera.params[3] + 0.5) / f - 0.5;
  }
  return c;
}

}  // namespace lightcap
