// lightcap import: recordings made without edge units into a session folder (docs/import.md, docs/cli.md).
#include <charconv>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "common/studio/studio_yaml.h"
#include "host/cli/commands.h"
#include "host/cli/pattern_option.h"
#include "host/cli/progress_line.h"
#include "host/import/session_import.h"

namespace lightcap::cli {
namespace {

struct ImportArgs {
  std::string out;
  bool force = false;
  std::string studio;
  std::string pattern;
  std::string model = "pinhole";
  std::string size;
  std::vector<std::pair<std::string, std::string>> folders;
  std::vector<std::pair<std::string, std::string>> multiview;
};

// "1920x1080" → width, height (each ≥ 1).
void ParseSize(const std::string& text, int* width, int* height) {
  const std::string usage = "--size: expected WIDTHxHEIGHT (e.g. 1920x1080), got '" + text + "'";
  const std::size_t x = text.find('x');
  if (x == std::string::npos) throw InputError(usage);
  const auto parse = [&](const std::string& s, int* v) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
    if (ec != std::errc() || end != s.data() + s.size() || *v < 1) throw InputError(usage);
  };
  parse(text.substr(0, x), width);
  parse(text.substr(x + 1), height);
}

CameraModel ParseModel(const std::string& name) {
  if (name == "pinhole") return PinholeBrownConrady{};
  if (name == "fisheye") return KannalaBrandt{};
  if (const std::optional<CameraModel> model = CameraModelFromName(name)) return *model;
  throw InputError("--model: expected pinhole, fisheye or one of " + KnownCameraModelNames() + ", got '" + name + "'");
}

import::CameraSources Sources(const std::vector<std::pair<std::string, std::string>>& given){import::CameraSources out;
for (const auto& [id, path] : given) out.emplace_back(id, path);
return out;
}  // namespace

// The imported cameras: the folders detected (with a progress line per camera) or the detection files read.
std::vector<import::ImportedCamera> ReadCameras(const ImportArgs& args, const CalibrationPattern& pattern, int width,
                                                int height) {
  if (!args.multiview.empty()) return import::ReadOpenCvMultiview(Sources(args.multiview), pattern, width, height);
  ProgressLine progress;
  return import::DetectSynchronisedFolders(
      Sources(args.folders), pattern, [&](const std::string& camera, int done, int total, int found) {
        progress.Update(camera + ": detecting the pattern", done, total, std::to_string(found) + " found");
      });
}

int Run(const ImportArgs& args) {
  if (args.folders.empty() == args.multiview.empty())
    throw InputError("import: give --camera ID FOLDER (image folders) or --opencv-multiview ID FILE, not both");
  if (args.studio.empty() == args.pattern.empty())
    throw InputError("import: give --studio STUDIO.yaml or --pattern KIND:ROWSxCOLS:SPACING (one of them)");
  int width = 0, height = 0;
  if (!args.size.empty()) ParseSize(args.size, &width, &height);
  const CameraModel model = ParseModel(args.model);  // before detection: a typo fails at once
  const std::optional<Studio> given =
      args.studio.empty() ? std::nullopt : std::optional<Studio>(LoadStudio(args.studio));
  const CalibrationPattern pattern = given ? given->pattern : ParsePattern(args.pattern);
  std::vector<import::ImportedCamera> cameras = ReadCameras(args, pattern, width, height);
  for (const import::ImportedCamera& c : cameras)
    std::printf("%s: pattern found in %d of %zu %s\n", c.id.c_str(), c.NumFound(), c.views.size(),
                args.multiview.empty() ? "images" : "frames");
  std::fflush(stdout);
  import::RequirePatternFound(cameras, pattern);
  Studio studio;
  if (given) {
    studio = *given;
    import::MatchStudio(studio, args.studio, &cameras);
  } else {
    studio = import::BuildStudio(cameras, pattern, model);
  }
  const import::ImportSummary s = import::WriteImportedSession(args.out, studio, cameras, args.force);
  std::printf("wrote %s: %zu cameras, %d views, %d detections (log/features.lclog, %llu records)\n", args.out.c_str(),
              cameras.size(), s.views, s.detections, static_cast<unsigned long long>(s.records));
  return 0;
}

}  // namespace lightcap::cli

void RegisterImportCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("import", "make a session folder from image folders or OpenCV detection files");
  auto args = std::make_shared<ImportArgs>();
  cmd->add_option("--out", args->out, "session folder to write")->required();
  cmd->add_flag("--force", args->force, "replace the content of a non-empty --out folder");
  cmd->add_option("--studio", args->studio, "studio description: cameras, sizes, pattern (docs/formats.md)");
  cmd->add_option("--pattern", args->pattern,
                  "without --studio: acircles:ROWSxCOLS:SPACING_M or chessboard:ROWSxCOLS:SQUARE_M (inner corners)");
  cmd->add_option("--model", args->model, "without --studio: pinhole (default), pinhole_rational or fisheye");
  cmd->add_option("--size", args->size, "image size WIDTHxHEIGHT of cameras given by detection files");
  cmd->add_option("--camera", args->folders, "ID FOLDER: a camera's images; the folders are one synchronised set");
  cmd->add_option("--opencv-multiview", args->multiview, "ID FILE: a camera's OpenCV multiview detections");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
