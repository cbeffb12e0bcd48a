// lightcap import: recordings made without edge units into a session folder (docs/import.md, docs/cli.md).
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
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
#include "host/import/video_import.h"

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
  std::vector<std::pair<std::string, std::string>> starts;  // ID SECONDS
  import::VideoSampling video;
  double fps = 0.0;  // 0: the videos' timestamps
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

import::CameraSources Sources(const std::vector<std::pair<std::string, std::string>>& given) {
  import::CameraSources out;
  for (const auto& [id, path] : given) out.emplace_back(id, path);
  return out;
}

// True when the --camera paths are video files, false when they are folders; InputError when they are mixed.
bool GivesVideos(const ImportArgs& args) {
  int videos = 0;
  for (const auto& [id, path] : args.folders) videos += import::IsVideoFile(path);
  if (videos > 0 && videos < static_cast<int>(args.folders.size()))
    throw InputError("import: --camera paths must all be folders (a synchronised set) or all video files, not both");
  return videos > 0;
}

// The video sources with their --start times; InputError for a --start of a camera that is not given.
std::vector<import::VideoSource> VideoSources(const ImportArgs& args) {
  std::vector<import::VideoSource> out;
  for (const auto& [id, path] : args.folders) out.push_back({id, path, 0.0});
  for (const auto& [id, text] : args.starts) {
    const auto it = std::find_if(out.begin(), out.end(), [&](const import::VideoSource& v) { return v.id == id; });
    if (it == out.end()) throw InputError("--start " + id + ": no --camera " + id + " video is given");
    char* end = nullptr;
    it->start_s = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size())
      throw InputError("--start " + id + ": expected a number of seconds, got '" + text + "'");
  }
  return out;
}

struct ImportedViews {
  std::vector<import::ImportedCamera> cameras;
  std::vector<int64_t> view_times_ns;  // empty: view k at (k + 1) s
  const char* unit = "images";
};

// The imported cameras: the folders or videos detected (with a progress line per camera) or the detection files.
ImportedViews ReadCameras(const ImportArgs& args, const CalibrationPattern& pattern, int width, int height) {
  if (!args.multiview.empty())
    return {import::ReadOpenCvMultiview(Sources(args.multiview), pattern, width, height), {}, "frames"};
  ProgressLine progress;
  const auto report = [&](const std::string& camera, int done, int total, int found) {
    progress.Update(camera + ": detecting the pattern", done, total, std::to_string(found) + " found");
  };
  if (GivesVideos(args)) {
    import::VideoSampling sampling = args.video;
    if (args.fps != 0.0) sampling.fps = args.fps;
    import::VideoViews v = import::DetectVideos(VideoSources(args), pattern, sampling, report);
    return {std::move(v.cameras), std::move(v.view_times_ns), "views"};
  }
  if (!args.starts.empty()) throw InputError("--start: only for video files (--camera ID VIDEO)");
  return {import::DetectSynchronisedFolders(Sources(args.folders), pattern, report), {}, "images"};
}

int Run(const ImportArgs& args) {
  if (args.folders.empty() == args.multiview.empty())
    throw InputError("import: give --camera ID PATH (image folders or videos) or --opencv-multiview ID FILE, not both");
  if (args.studio.empty() == args.pattern.empty())
    throw InputError("import: give --studio STUDIO.yaml or --pattern KIND:ROWSxCOLS:SPACING (one of them)");
  int width = 0, height = 0;
  if (!args.size.empty()) ParseSize(args.size, &width, &height);
  const CameraModel model = ParseModel(args.model);  // before detection: a typo fails at once
  const std::optional<Studio> given =
      args.studio.empty() ? std::nullopt : std::optional<Studio>(LoadStudio(args.studio));
  const CalibrationPattern pattern = given ? given->pattern : ParsePattern(args.pattern);
  ImportedViews read = ReadCameras(args, pattern, width, height);
  std::vector<import::ImportedCamera>& cameras = read.cameras;
  for (const import::ImportedCamera& c : cameras) {
    std::printf("%s: pattern found in %d of %zu %s", c.id.c_str(), c.NumFound(), c.views.size(), read.unit);
    if (c.num_moving > 0) std::printf(" (%d detections dropped: the pattern was moving)", c.num_moving);
    std::printf("\n");
  }
  std::fflush(stdout);
  import::RequirePatternFound(cameras, pattern);
  Studio studio;
  if (given) {
    studio = *given;
    import::MatchStudio(studio, args.studio, &cameras);
  } else {
    studio = import::BuildStudio(cameras, pattern, model);
  }
  const import::ImportSummary s = import::WriteImportedSession(args.out, studio, cameras, args.force, read.view_times_ns);
  std::printf("wrote %s: %zu cameras, %d views, %d detections (log/features.lclog, %llu records)\n", args.out.c_str(),
              cameras.size(), s.views, s.detections, static_cast<unsigned long long>(s.records));
  return 0;
}

}  // namespace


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
  cmd->add_option("--camera", args->folders,
                  "ID PATH: a camera's image folder (the folders are one synchronised set) or video file");
  cmd->add_option("--start", args->starts, "ID SECONDS: camera ID's video starts this late on the common clock");
  cmd->add_option("--fps", args->fps, "videos: frame i at i / FPS instead of the stream's timestamps");
  cmd->add_option("--view-interval", args->video.interval_s, "videos: seconds between sampled instants (0.5)");
  cmd->add_option("--max-motion", args->video.max_motion_px,
                  "videos: largest pattern motion between two frames of a view, pixels (0.3)");
  cmd->add_option("--min-view-change", args->video.min_view_change_px,
                  "videos: a new view's pattern moved this much in some camera, pixels (2)");
  cmd->add_option("--opencv-multiview", args->multiview, "ID FILE: a camera's OpenCV multiview detections");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
