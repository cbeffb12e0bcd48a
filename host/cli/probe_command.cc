// lightcap probe list | config | capture | response: the probe DSLR through libgphoto2 and its recovered response
// (docs/capture.md "Camera control", docs/cli.md). Camera failures exit 1 with one line, bad input 2.
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/session/probe_files.h"
#include "common/session/response_file.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"
#include "host/probe/gphoto_camera.h"
#include "host/probe/probe_capture.h"
#include "host/probe/response_recovery.h"
#include "host/serve/control_client.h"

namespace lightcap::cli {
namespace {

void MarkInLiveSession(const session::SessionPaths& paths, const probe::ProbeCaptureResult& result);

struct CameraArgs {
  std::string model;
  std::string port;
};

// Camera errors are the command's result, not bad input: one line, exit 1.
template <typename Fn>
int WithCamera(Fn&& fn) {
  try {
    return fn();
  } catch (const probe::CameraError& e) {
    std::fprintf(stderr, "lightcap: %s\n", e.what());
    return 1;
  }
}

int List() {
  return WithCamera([] {
    const std::vector<probe::DetectedCamera> cams = probe::DetectCameras();
    if (cams.empty()) {
      std::fprintf(stderr,
                   "lightcap: no camera found by libgphoto2 (gphoto2 --auto-detect lists none); connect the probe "
                   "DSLR by USB and switch it on\n");
      return 1;
    }
    for (const probe::DetectedCamera& c : cams) std::printf("%s\t%s\n", c.model.c_str(), c.port.c_str());
    return 0;
  });
}

void PrintSetting(const probe::CameraSetting& s) {
  std::printf("  %s = '%s' (%s, '%s'%s)", s.name.c_str(), s.value.c_str(),
              std::string(probe::SettingTypeName(s.type)).c_str(), s.label.c_str(), s.read_only ? ", read-only" : "");
  if (!s.choices.empty()) {
    std::printf("; choices:");
    for (std::size_t i = 0; i < s.choices.size(); ++i) std::printf("%s '%s'", i ? "," : "", s.choices[i].c_str());
  }
  if (s.type == probe::CameraSetting::Type::kRange)
    std::printf("; range %g … %g step %g", s.range_min, s.range_max, s.range_step);
  std::printf("\n");
}

int Config(const CameraArgs& args, bool all) {
  return WithCamera([&] {
    probe::GphotoCamera camera = probe::GphotoCamera::Open({args.model, args.port});
    std::printf("%s on %s (capture %s, configuration %s)\n", camera.model().c_str(), camera.port().c_str(),
                camera.CanCapture() ? "yes" : "no", camera.CanConfigure() ? "yes" : "no");
    for (const probe::ExposureSetting e :
         {probe::ExposureSetting::kShutterSpeed, probe::ExposureSetting::kAperture, probe::ExposureSetting::kIso}) {
      const std::optional<probe::CameraSetting> s = camera.FindSetting(e);
      std::printf("%s:", std::string(probe::ExposureSettingName(e)).c_str());
      if (s) {
        std::printf(" this body calls it '%s' (%s)\n", s->name.c_str(), s->path.c_str());
        PrintSetting(*s);
      } else {
        std::printf(" none (looked for %s)\n", probe::ExposureSettingCandidates(e).c_str());
      }
    }
    if (all) {
      std::printf("all settings:\n");
      for (const probe::CameraSetting& s : camera.ListConfig()) {
        if (s.type == probe::CameraSetting::Type::kWindow || s.type == probe::CameraSetting::Type::kSection)
          std::printf(" %s (%s)\n", s.path.c_str(), s.label.c_str());
        else
          PrintSetting(s);
      }
    }
    return 0;
  });
}

struct CaptureArgs {
  CameraArgs camera;
  std::string session;
  std::string bracket;
  std::string iso;
  double aperture = 0;
  int index = -1;
  std::string purpose = "lights";
  std::string camera_id;
};

std::vector<double> ParseBracket(const std::string& text) {
  std::vector<double> out;
  std::size_t start = 0;
  for (int item = 1;; ++item) {
    const std::size_t comma = text.find(',', start);
    const std::string piece = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::string why;
    const std::optional<double> t = probe::ParseShutterSpeed(piece, &why);
    if (!t) throw InputError("--bracket: item " + std::to_string(item) + ": " + why);
    out.push_back(*t);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// The probe camera's id for a new captures file: studio.yaml's probe camera, or --camera-id.
std::string ProbeCameraId(const session::SessionPaths& paths, const std::string& camera_id_arg) {
  if (!camera_id_arg.empty()) return camera_id_arg;
  if (!std::filesystem::exists(paths.StudioYaml()))
    throw InputError(paths.StudioYaml().string() +
                     ": no such file: the first capture needs the probe camera's id (the session's studio.yaml, or "
                     "--camera-id ID)");
  const Studio studio = session::ReadSessionStudio(paths);
  const std::vector<const StudioCamera*> probes = studio.CamerasWithRole(CameraRole::kProbe);
  if (probes.empty())
    throw InputError(InputLocation{paths.StudioYaml().string(), 0, "cameras"}, "no camera with role: probe");
  return probes.front()->id;
}

int Capture(const CaptureArgs& args) {
  // Everything that can be checked without the camera first: exit 2 before a shutter fires.
  const session::SessionPaths paths(args.session);
  if (!std::filesystem::is_directory(paths.root())) throw InputError(args.session + ": no such session folder");
  probe::ProbeCaptureRequest request;
  request.purpose = args.purpose == "hand_eye" ? probe::CapturePurpose::kHandEye : probe::CapturePurpose::kLights;
  if (!args.bracket.empty()) request.bracket_s = ParseBracket(args.bracket);
  request.iso = args.iso;
  request.aperture_f = args.aperture;
  const std::filesystem::path yaml =
      request.purpose == probe::CapturePurpose::kLights ? paths.CapturesYaml() : paths.HandEyeCapturesYaml();
  session::ProbeCaptures captures;
  if (std::filesystem::exists(yaml)) {
    captures = session::ReadProbeCaptures(yaml);
    if (!args.camera_id.empty() && args.camera_id != captures.camera_id)
      throw InputError(InputLocation{yaml.string(), 0, "camera_id"},
                       "'" + captures.camera_id + "', not --camera-id '" + args.camera_id + "'");
  } else {
    captures.camera_id = ProbeCameraId(paths, args.camera_id);
  }
  const int count = static_cast<int>(captures.captures.size());
  request.index = args.index < 0 ? count : args.index;
  if (request.index > count)
    throw InputError("--index " + std::to_string(request.index) + ": " + yaml.string() + " holds " +
                     std::to_string(count) + " captures (indices 0 … " + std::to_string(count) +
                     "; equal to the count appends, lower retakes)");

  return WithCamera([&] {
    probe::GphotoCamera camera = probe::GphotoCamera::Open({args.camera.model, args.camera.port});
    const probe::ProbeCaptureResult result = probe::CaptureProbe(camera, paths.root(), request);
    for (const std::string& note : result.notes) std::fprintf(stderr, "lightcap: %s\n", note.c_str());
    const session::ProbeCapture entry = probe::ToProbeCapture(result);
    if (request.index == count)
      captures.captures.push_back(entry);
    else
      captures.captures[static_cast<std::size_t>(request.index)] = entry;
    session::WriteProbeCaptures(captures, yaml);
    std::printf("%s %d: %zu exposure%s on %s at %lld ns (mid-bracket, span %.3f s):",
                request.purpose == probe::CapturePurpose::kLights ? "probe" : "station", result.index,
                result.image_files.size(), result.image_files.size() == 1 ? "" : "s", camera.model().c_str(),
                static_cast<long long>(result.capture_timestamp_ns), 1e-9 * static_cast<double>(result.span_ns));
    for (std::size_t k = 0; k < result.image_files.size(); ++k)
      std::printf(" %s (%.6g s)", result.image_files[k].c_str(), result.exposure_times_s[k]);
    std::printf("; %s %s\n", request.index == count ? "appended to" : "replaced in", yaml.string().c_str());
    MarkInLiveSession(paths, result);
    return 0;
  });
}

// When `lightcap serve` records this session (its serve.json is there), the capture is marked in the live log
// too (docs/serve.md "Probe captures"). The files and captures.yaml are already written: a host that does not
// answer is a warning, not a failure.
void MarkInLiveSession(const session::SessionPaths& paths, const probe::ProbeCaptureResult& result) {
  if (!std::filesystem::exists(paths.root() / "serve.json")) return;
  try {
    const v1::ProbeCaptureEvent e = probe::ToProbeCaptureEvent(result);
    const nlohmann::json request{
        {"op", "capture"}, {"probe_index", e.probe_index()}, {"capture_timestamp_ns", e.capture_timestamp_ns()},
        {"image_files", std::vector<std::string>(e.image_files().begin(), e.image_files().end())},
        {"exposure_times_s", std::vector<double>(e.exposure_times_s().begin(), e.exposure_times_s().end())},
        {"purpose", e.purpose() == v1::CAPTURE_HAND_EYE ? "hand_eye" : "lights"}};
    const nlohmann::json reply = serve::ControlRequest(serve::ControlEndpointOf(paths.root()), request, 3000);
    if (reply.value("ok", false))
      std::printf("marked in the live session (lightcap serve)\n");
    else
      std::fprintf(stderr, "lightcap: warning: the capture is saved, but lightcap serve refused the mark: %s\n",
                   reply.value("error", std::string("?")).c_str());
  } catch (const InputError& e) {
    std::fprintf(stderr, "lightcap: warning: the capture is saved, but the live session was not told: %s\n", e.what());
  }
}

struct ResponseArgs {
  std::string session;
  int captures = 0;  // 0 = all bracketed captures with the first one's bracket
  std::string out;
  probe::ResponseRecoveryOptions options;
};

int Response(const ResponseArgs& args) {
  const session::SessionPaths paths(args.session);
  if (!std::filesystem::exists(paths.CapturesYaml()))
    throw InputError(paths.CapturesYaml().string() + ": no probe captures");
  const session::ProbeCaptures captures = session::ReadProbeCaptures(paths.CapturesYaml());
  std::string why;
  if (!args.options.Check(&why)) throw InputError("probe response: " + why);
  // The captures with the first bracketed capture's exposure times (Debevec fits one bracket).
  const session::ProbeCapture* reference = nullptr;
  std::vector<std::vector<probe::Exposure>> sets;
  int skipped = 0;
  for (const session::ProbeCapture& c : captures.captures) {
    if (c.brackets.size() < 2) continue;
    if (args.captures > 0 && static_cast<int>(sets.size()) == args.captures) break;
    if (!reference) reference = &c;
    bool same = c.brackets.size() == reference->brackets.size();
    for (std::size_t k = 0; same && k < c.brackets.size(); ++k)
      same = std::abs(c.brackets[k].exposure_time_s / reference->brackets[k].exposure_time_s - 1) < 1e-6;
    if (!same) {
      ++skipped;
      continue;
    }
    std::vector<probe::Exposure> set;
    for (const session::ProbeBracket& b : c.brackets) {
      const std::filesystem::path path = paths.Resolve(b.file);
      if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such file");
      cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      if (image.empty()) throw InputError(path.string() + ": unreadable image");
      if (image.type() != CV_8UC3)
        throw InputError(path.string() + ": not an 8-bit RGB exposure (OpenCV type " + std::to_string(image.type()) +
                         "); Debevec recovery is for 8-bit JPEG/PNG brackets (16-bit/RAW: use source linear_raw)");
      set.push_back({std::move(image), b.exposure_time_s});
    }
    sets.push_back(std::move(set));
  }
  if (sets.empty())
    throw InputError(InputLocation{paths.CapturesYaml().string(), 0, "captures"},
                     "no capture with a bracket of 2 or more exposures");
  probe::RecoveredResponse r;
  try {
    r = probe::RecoverResponseDebevec(sets, args.options);
  } catch (const std::invalid_argument& e) {
    throw InputError(paths.CapturesYaml().string() + ": " + e.what());
  }
  session::ProbeResponse file;
  file.camera_id = captures.camera_id;
  file.bits = 8;
  file.gain = r.table.gain;
  file.source = "recovered";
  file.exposure_of_dn = r.table.exposure_of_dn;
  const std::filesystem::path out = args.out.empty() ? paths.ProbeResponseYaml() : std::filesystem::path(args.out);
  session::WriteProbeResponse(file, out);
  std::printf(
      "recovered the response from %d captures x %d exposures (%d sampled pixels, lambda %g; %d captures with another "
      "bracket skipped); channels agree within %.3f stop; x(128) = %.4f; wrote %s\n",
      r.captures, r.exposures, r.samples_used, args.options.lambda, skipped, r.channel_spread_stops,
      r.table.exposure_of_dn[128], out.string().c_str());
  return 0;
}

void AddCameraOptions(CLI::App* cmd, CameraArgs* args) {
  cmd->add_option("--camera", args->model, "camera model as libgphoto2 names it (lightcap probe list)");
  cmd->add_option("--port", args->port, "port (usb:001,004; disk:/folder for Directory Browse)");
}

}  // namespace

void RegisterProbeCommand(CLI::App& app, CommandAction* action) {
  CLI::App* probe = app.add_subcommand("probe", "the probe DSLR through libgphoto2: list, config, capture, response");
  probe->require_subcommand(1);

  CLI::App* list = probe->add_subcommand("list", "list the cameras libgphoto2 detects (model and port)");
  list->callback([action] { *action = [] { return List(); }; });

  CLI::App* config = probe->add_subcommand("config", "print the exposure settings the capture uses and their choices");
  auto config_args = std::make_shared<CameraArgs>();
  auto all = std::make_shared<bool>(false);
  AddCameraOptions(config, config_args.get());
  config->add_flag("--all", *all, "print every setting of the body too");
  config->callback([action, config_args, all] { *action = [config_args, all] { return Config(*config_args, *all); }; });

  CLI::App* capture = probe->add_subcommand("capture", "take one probe capture or bracket into a session folder");
  auto cap = std::make_shared<CaptureArgs>();
  capture->add_option("--session", cap->session, "session folder (docs/formats.md)")->required();
  AddCameraOptions(capture, &cap->camera);
  capture->add_option("--bracket", cap->bracket,
                      "exposure times, e.g. \"1/8000,1/2000,1/500,1/125,1/30\" (default: one exposure at the body's "
                      "current shutter speed)");
  capture->add_option("--iso", cap->iso, "ISO choice to set first, as the body writes it (e.g. 100)");
  capture->add_option("--aperture", cap->aperture, "f-number to set first (e.g. 8)")->check(CLI::PositiveNumber);
  capture->add_option("--index", cap->index, "capture index (default: the number of captures so far)")
      ->check(CLI::NonNegativeNumber);
  capture->add_option("--purpose", cap->purpose, "lights (probes/captures.yaml) or hand_eye (handeye/captures.yaml)")
      ->check(CLI::IsMember({"lights", "hand_eye"}));
  capture->add_option("--camera-id", cap->camera_id,
                      "the probe camera's id for a new captures file (default: studio.yaml's probe camera)");
  capture->callback([action, cap] { *action = [cap] { return Capture(*cap); }; });

  CLI::App* response = probe->add_subcommand(
      "response",
      "recover the probe camera's response from the session's brackets (Debevec) into probes/response.yaml");
  auto resp = std::make_shared<ResponseArgs>();
  response->add_option("--session", resp->session, "session folder (docs/formats.md)")->required();
  response->add_option("--captures", resp->captures, "use the first N bracketed captures (default: all)")
      ->check(CLI::PositiveNumber);
  response->add_option("--samples", resp->options.samples, "pixels sampled (default 150)")->check(CLI::Range(50, 2000));
  response->add_option("--lambda", resp->options.lambda, "Debevec's smoothness weight (default 10)")
      ->check(CLI::PositiveNumber);
  response->add_option("--out", resp->out, "output file (default SESSION/probes/response.yaml)");
  response->callback([action, resp] { *action = [resp] { return Response(*resp); }; });
}

}  // namespace lightcap::cli
