// One probe capture or bracket from the probe DSLR into the session folder (host/probe/probe_capture.h).
#include "host/probe/probe_capture.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <optional>

#include "common/base/error.h"
#include "common/session/session_folder.h"

namespace lightcap::probe {
namespace {

int64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string Extension(const std::string& camera_name) {
  const std::size_t dot = camera_name.rfind('.');
  if (dot == std::string::npos || dot + 1 == camera_name.size()) return ".jpg";
  std::string ext = camera_name.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string Seconds(double s) {
  char buf[32];
  if (s < 1.0)
    std::snprintf(buf, sizeof buf, "1/%.4g s", 1.0 / s);
  else
    std::snprintf(buf, sizeof buf, "%.4g s", s);
  return buf;
}

std::string ChoiceList(const CameraSetting& s) {
  std::string out;
  for (const std::string& c : s.choices) out += (out.empty() ? "" : ", ") + c;
  return out;
}

// The f-number a choice stands for: "f/8", "F8", "8", "f/5.6".
std::optional<double> FNumberOf(std::string_view choice) {
  while (!choice.empty() && (choice.front() == 'f' || choice.front() == 'F' || choice.front() == '/'))
    choice.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(choice.data(), choice.data() + choice.size(), v);
  if (ec != std::errc() || end != choice.data() + choice.size() || !(v > 0)) return std::nullopt;
  return v;
}

void SetIso(GphotoCamera& camera, const std::string& iso) {
  const std::optional<CameraSetting> s = camera.FindSetting(ExposureSetting::kIso);
  if (!s)
    throw CameraError(CameraError::Kind::kUnsupported, camera.model() + " on " + camera.port() +
                                                           ": no ISO setting (looked for " +
                                                           ExposureSettingCandidates(ExposureSetting::kIso) + ")");
  if (!s->choices.empty() && std::find(s->choices.begin(), s->choices.end(), iso) == s->choices.end())
    throw InputError("--iso " + iso + ": not an ISO choice of " + camera.model() + " (setting '" + s->name +
                     "': " + ChoiceList(*s) + ")");
  camera.SetSetting(s->name, iso);
}

void SetAperture(GphotoCamera& camera, double f) {
  const std::optional<CameraSetting> s = camera.FindSetting(ExposureSetting::kAperture);
  if (!s)
    throw CameraError(CameraError::Kind::kUnsupported, camera.model() + " on " + camera.port() +
                                                           ": no aperture setting (looked for " +
                                                           ExposureSettingCandidates(ExposureSetting::kAperture) + ")");
  for (const std::string& c : s->choices) {
    const std::optional<double> v = FNumberOf(c);
    if (v && std::abs(*v - f) < 1e-6 * f) {
      camera.SetSetting(s->name, c);
      return;
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", f);
  throw InputError(std::string("--aperture ") + buf + ": not an aperture choice of " + camera.model() + " (setting '" +
                   s->name + "': " + ChoiceList(*s) + ")");
}

}  // namespace

std::string ProbeImageName(CapturePurpose purpose, int index, int bracket, const std::string& extension) {
  std::string name = purpose == CapturePurpose::kLights ? "probes/probe_" : "handeye/capture_";
  name += session::IndexText(index);
  if (bracket >= 0) name += "_b" + std::to_string(bracket);
  return name + extension;
}

ProbeCaptureResult CaptureProbe(GphotoCamera& camera, const std::filesystem::path& session_root,
                                const ProbeCaptureRequest& request) {
  if (request.index < 0) throw InputError("--index " + std::to_string(request.index) + ": must be >= 0");
  if (!request.iso.empty()) SetIso(camera, request.iso);
  if (request.aperture_f > 0) SetAperture(camera, request.aperture_f);

  ProbeCaptureResult result;
  result.index = request.index;
  result.purpose = request.purpose;

  // The exposure time of every shot: set (bracket) or read (single exposure) before the first capture, so that a
  // body without a usable shutter speed setting fails before it takes anything.
  std::vector<double> times;
  if (request.bracket_s.empty()) {
    const std::optional<CameraSetting> s = camera.FindSetting(ExposureSetting::kShutterSpeed);
    std::string why;
    const std::optional<double> t = s ? ParseShutterSpeed(s->value, &why) : std::nullopt;
    if (!t)
      throw CameraError(CameraError::Kind::kUnsupported,
                        camera.model() + " on " + camera.port() + ": cannot record the exposure time: " +
                            (s ? "shutter speed '" + s->name + "' reads '" + s->value + "': " + why
                               : "no shutter speed setting (looked for " +
                                     ExposureSettingCandidates(ExposureSetting::kShutterSpeed) + ")"));
    times.push_back(*t);
  }

  const std::size_t n = request.bracket_s.empty() ? 1 : request.bracket_s.size();
  std::vector<CameraFilePath> shots;
  int64_t first_start = 0, last_end = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!request.bracket_s.empty()) {
      const ShutterSpeedChoice c = camera.SetShutterSpeed(request.bracket_s[k]);
      if (!c.exact) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "bracket %zu: %s requested, nearest choice '%s' (%.2f stop off)", k,
                      Seconds(c.requested_s).c_str(), c.choice.c_str(), std::log2(c.chosen_s / c.requested_s));
        result.notes.emplace_back(buf);
      }
      times.push_back(c.readback_s);
    }
    const int64_t start = NowNs();
    shots.push_back(camera.Capture());
    const int64_t end = NowNs();
    if (k == 0) first_start = start;
    last_end = end;
  }
  result.capture_timestamp_ns = first_start + (last_end - first_start) / 2;
  result.span_ns = last_end - first_start;

  const std::filesystem::path folder =
      session_root / (request.purpose == CapturePurpose::kLights ? "probes" : "handeye");
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError(folder.string() + ": cannot create the folder (" + ec.message() + ")");
  for (std::size_t k = 0; k < shots.size(); ++k) {
    const std::string name = ProbeImageName(
        request.purpose, request.index, request.bracket_s.empty() ? -1 : static_cast<int>(k), Extension(shots[k].name));
    camera.Download(shots[k], session_root / name);
    if (camera.CanDelete()) camera.Delete(shots[k]);
    result.image_files.push_back(name);
    result.exposure_times_s.push_back(times[k]);
  }
  return result;
}

session::ProbeCapture ToProbeCapture(const ProbeCaptureResult& result) {
  session::ProbeCapture c;
  c.probe_index = result.index;
  c.capture_timestamp_ns = result.capture_timestamp_ns;
  for (std::size_t k = 0; k < result.image_files.size(); ++k)
    c.brackets.push_back({result.image_files[k], result.exposure_times_s[k]});
  return c;
}

v1::ProbeCaptureEvent ToProbeCaptureEvent(const ProbeCaptureResult& result) {
  v1::ProbeCaptureEvent e;
  e.set_probe_index(static_cast<uint32_t>(result.index));
  e.set_capture_timestamp_ns(result.capture_timestamp_ns);
  for (const std::string& f : result.image_files) e.add_image_files(f);
  for (const double t : result.exposure_times_s) e.add_exposure_times_s(t);
  e.set_purpose(result.purpose == CapturePurpose::kLights ? v1::CAPTURE_LIGHTS : v1::CAPTURE_HAND_EYE);
  return e;
}

}  // namespace lightcap::probe
