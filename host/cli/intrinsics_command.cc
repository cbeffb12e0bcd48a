// lightcap intrinsics: one camera's intrinsics from images of a calibration pattern (docs/cli.md, docs/calibration.md).
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <charconv>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/io/calibration_file.h"
#include "common/io/text_file.h"
#include "host/calib/calibration_report.h"
#include "host/calib/calibrator.h"
#include "host/calib/image_observations.h"
#include "host/cli/commands.h"
#include "host/cli/pattern_option.h"
#include "host/cli/progress_line.h"

namespace lightcap::cli {
namespace {

struct IntrinsicsArgs {
  std::string model = "pinhole";
  std::string pattern;
  std::vector<std::string> images;
  std::string out = "intrinsics.yaml";
  std::string camera_id = "camera";
  double sigma_px = 0.5;
};

int Run(const IntrinsicsArgs& args) {
  const std::optional<calib::CalibrationModel> model = calib::ModelFromName(args.model);
  if (!model) {
    throw InputError("--model: unknown model '" + args.model + "' (known: " + calib::KnownModelNames() + ")");
  }
  if (args.pattern.empty()) throw InputError("--pattern is required (e.g. --pattern chessboard:6x9:0.025)");
  const CalibrationPattern pattern = ParsePattern(args.pattern);
  std::vector<std::filesystem::path> images(args.images.begin(), args.images.end());
  std::vector<calib::ImageDetectionRecord> records;
  calib::ImageObservationOptions options;
  options.sigma_px = args.sigma_px;
  ProgressLine progress;
  const calib::CalibrationData data = calib::ObservationsFromImages(
      images, pattern, *model, args.camera_id, options, &records, [&](int done, int total) {
        const calib::ImageDetectionRecord& r = records.back();
        progress.Update("detecting", done, total,
                        r.path.filename().string() + ": " + (r.found ? PatternDetectionMethodName(r.method) : "not found"));
      });
  for (const calib::ImageDetectionRecord& r : records) {
    if (!r.found) std::fprintf(stderr, "lightcap: note: %s: %s\n", r.path.string().c_str(), r.message.c_str());
  }
  calib::CalibrationOptions calibration;
  calibration.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  const calib::CalibrationResult result = calib::Calibrate(data, calibration);
  for (const std::string& n : result.notes) std::fprintf(stderr, "lightcap: note: %s\n", n.c_str());

  const std::filesystem::path out(args.out);
  OpenCvCameraCalibration file;
  file.intrinsics = calib::ToCameraIntrinsics(*model, data.cameras[0].width, data.cameras[0].height,
                                              result.estimate.intrinsics[0]);
  file.avg_reprojection_error_px = result.summary.rms_px;
  file.nframes = static_cast<int>(data.observations.size());
  file.board_width = pattern.cols;
  file.board_height = pattern.rows;
  file.square_size = pattern.spacing_m;
  if (std::holds_alternative<PinholeRational>(*model)) file.flags = cv::CALIB_RATIONAL_MODEL;
  WriteOpenCvCalibrationFile(file, out);
  const std::filesystem::path stem = out.parent_path() / out.stem();
  WriteTextFileAtomically(stem.string() + "_summary.yaml", calib::CalibrationSummaryYaml(data, result));
  calib::WriteCalibrationReport(data, result, stem.string() + "_report");
  const auto& K = result.estimate.intrinsics[0];
  std::printf("%s (%s) from %zu of %zu images: fx %.3f fy %.3f cx %.3f cy %.3f px, RMS %.3f px, %zu points rejected\n",
              args.camera_id.c_str(), std::string(calib::ModelName(*model)).c_str(), data.observations.size(),
              images.size(), K[0], K[1], K[2], K[3], result.summary.rms_px, result.summary.rejected.size());
  std::printf("wrote %s, %s_summary.yaml, %s_report/\n", out.string().c_str(), stem.string().c_str(),
              stem.string().c_str());
  if (!result.usable) {
    std::fprintf(stderr, "lightcap: %s\n", result.problem.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

void RegisterIntrinsicsCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("intrinsics", "calibrate one camera's intrinsics from images of a pattern");
  auto args = std::make_shared<IntrinsicsArgs>();
  cmd->add_option("--model", args->model, "pinhole (default), pinhole_rational or fisheye");
  cmd->add_option("--pattern", args->pattern,
                  "acircles:ROWSxCOLS:SPACING_M (circle rows x circles per row) or chessboard:ROWSxCOLS:SQUARE_M "
                  "(inner corners)");
  cmd->add_option("--out", args->out, "OpenCV calibration file to write (default intrinsics.yaml)");
  cmd->add_option("--camera-id", args->camera_id, "camera id in messages and the summary (default camera)");
  cmd->add_option("--sigma", args->sigma_px, "pixel σ of a detected point (default 0.5)")->check(CLI::PositiveNumber);
  cmd->add_option("IMAGES", args->images, "images of the pattern, one view each")->required();
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
