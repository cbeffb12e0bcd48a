// Names, sizes, conversions and projection for the calibration camera models.
#include "host/calib/calibration_model.h"

namespace lightcap::calib {

std::string_view ModelName(const CalibrationModel& model) {
  return std::visit([](const auto& m) -> std::string_view { return std::decay_t<decltype(m)>::kName; }, model);
}

int ModelNumParams(const CalibrationModel& model) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kNumParams; }, model);
}

bool IsFisheye(const CalibrationModel& model) { return std::holds_alternative<KannalaBrandt>(model); }

std::optional<CalibrationModel> ModelFromName(std::string_view name) {
  if (name == "pinhole" || name == PinholeBrownConrady::kName) return PinholeBrownConrady{};
  if (name == "fisheye" || name == KannalaBrandt::kName) return KannalaBrandt{};
  if (name == PinholeRational::kName) return PinholeRational{};
  return std::nullopt;
}

std::string KnownModelNames() { return "pinhole (pinhole_brown_conrady), pinhole_rational, fisheye (kannala_brandt)"; }

CalibrationModel FromCameraModel(const CameraModel& model) { return model; }

CameraIntrinsics ToCameraIntrinsics(const CalibrationModel& model, int width, int height,
                                    const std::vector<double>& params) {
  CameraIntrinsics out;
  out.model = model;
  out.width = width;
  out.height = height;
  out.params = params;
  return out;
}

bool ProjectPoint(const CalibrationModel& model, const double* params, const Eigen::Vector3d& p_cam,
                  Eigen::Vector2d* uv) {
  return std::visit(
      [&](const auto& m) {
        using Model = std::decay_t<decltype(m)>;
        double out[2];
        if (!Model::Project(params, p_cam.data(), out)) return false;
        *uv = Eigen::Vector2d(out[0], out[1]);
        return uv->allFinite();
      },
      model);
}

}  // namespace lightcap::calib
