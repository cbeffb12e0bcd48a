// lightcap check: validates a studio description, prints what it holds, optionally writes its known cameras as an
// OpenCV calibration file.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "common/io/calibration_file.h"
#include "common/studio/studio.h"
#include "common/studio/studio_yaml.h"
#include "host/cli/commands.h"

namespace lightcap::cli {
namespace {

int Check(const std::string& studio_path, const std::string& calibration_out) {
  const Studio studio = LoadStudio(studio_path);  // InputError (file:line: field: problem) on anything wrong
  std::printf("%s: studio '%s' (lightcap.studio/%d) is valid\n", studio_path.c_str(), studio.name.c_str(),
              studio.version);
  MultiCameraCalibration known;
  for (const StudioCamera& cam : studio.cameras) {
    std::string line = "  camera " + cam.id + " (" + std::string(CameraRoleName(cam.role)) + ", " +
                       std::string(CameraModelName(cam.intrinsics.model)) + " " +
                       std::to_string(cam.intrinsics.width) + "x" + std::to_string(cam.intrinsics.height) + ")";
    line += cam.HasIntrinsicParams() ? ": intrinsics known" : ": intrinsics to calibrate";
    if (cam.T_world_cam) {
      const Eigen::Vector3d& c = cam.T_world_cam->translation;
      char buf[96];
      std::snprintf(buf, sizeof(buf), ", at (%.3f, %.3f, %.3f) m", c.x(), c.y(), c.z());
      line += buf;
    }
    if (!cam.unit_id.empty()) line += ", unit " + cam.unit_id;
    std::printf("%s\n", line.c_str());
    if (cam.HasIntrinsicParams() && cam.T_world_cam) {
      CalibratedCamera out;
      out.id = cam.id;
      out.role = cam.role;
      out.intrinsics = cam.intrinsics;
      out.T_world_cam = *cam.T_world_cam;
      known.cameras.push_back(std::move(out));
    }
  }
  const CalibrationPattern& p = studio.pattern;
  std::printf("  pattern: %s %dx%d, spacing %.4f m (%d points)\n", std::string(PatternKindName(p.kind)).c_str(),
              p.rows, p.cols, p.spacing_m, p.NumPoints());
  if (studio.rig) {
    std::printf("  rig: %zu markers in %zu colour classes, T_rig_cam %s\n", studio.rig->markers.size(),
                studio.rig->color_classes.size(), studio.rig->T_rig_cam ? "known" : "to calibrate (lightcap handeye)");
  } else {
    std::printf("  rig: none (needed for probing)\n");
  }
  if (studio.radiometric_alpha) {
    std::printf("  radiometric alpha: %.6g per rad^2 (C(θ) = αθ² + 1 at 90°: %.4f)\n", *studio.radiometric_alpha,
                *studio.radiometric_alpha * (M_PI / 2) * (M_PI / 2) + 1);
  }
  if (!calibration_out.empty()) {
    if (known.cameras.empty()) {
      std::fprintf(stderr, "lightcap: %s: no camera has both intrinsics and a pose: nothing to write to %s\n",
                   studio_path.c_str(), calibration_out.c_str());
      return 1;
    }
    WriteCalibrationFile(known, calibration_out);
    std::printf("wrote %zu cameras with known intrinsics and pose to %s (OpenCV FileStorage)\n", known.cameras.size(),
                calibration_out.c_str());
  }
  return 0;
}

}  // namespace

void RegisterCheckCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("check", "validate a studio description (docs/formats.md) and summarise it");
  auto studio = std::make_shared<std::string>();
  auto calibration_out = std::make_shared<std::string>();
  cmd->add_option("STUDIO", *studio, "studio description (studio.yaml)")->required();
  cmd->add_option("--calibration-out", *calibration_out,
                  "write the cameras whose intrinsics and pose are known as an OpenCV FileStorage calibration file");
  cmd->callback([action, studio, calibration_out] {
    *action = [studio, calibration_out] { return Check(*studio, *calibration_out); };
  });
}

}  // namespace lightcap::cli
