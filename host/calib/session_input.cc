// Session folder → calibration input: log records of the calibration phase grouped into views, principal images.
#include "host/calib/session_input.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "common/base/error.h"
#include "common/session/session_log.h"
#include "common/wire/pattern_wire.h"

namespace lightcap::calib {
namespace {

// Pattern detections that are not the studio's pattern, tallied by what they are, so a studio.yaml that
// contradicts the session (rows and cols swapped, another board) is named with its real cause.
class OtherPatterns {
 public:
  explicit OtherPatterns(const CalibrationPattern& studio) : studio_(studio) {}

  // True when p is the studio's pattern; otherwise counts p under its kind and size.
  bool Matches(const v1::PatternDetection& p) {
    const int rows = static_cast<int>(p.rows()), cols = static_cast<int>(p.cols());
    if (p.kind() == wire::WirePatternKind(studio_.kind) && rows == studio_.rows && cols == studio_.cols) {
      ++matched_;
      return true;
    }
    ++others_[Text(p.kind(), rows, cols)];
    if (p.kind() == wire::WirePatternKind(studio_.kind) && rows == studio_.cols && cols == studio_.rows) ++swapped_;
    return false;
  }

  // Throws when no detection is the studio's pattern but some are another; otherwise adds a note naming them.
  void Report(const std::string& studio_yaml, SessionInputReport* report) const {
    if (others_.empty()) return;
    int total = 0;
    std::string what;
    for (const auto& [text, n] : others_) {
      total += n;
      what += (what.empty() ? "" : ", ") + std::to_string(n) + " " + text;
    }
    const std::string studio = Text(wire::WirePatternKind(studio_.kind), studio_.rows, studio_.cols);
    const std::string hint = swapped_ > 0 ? ": are rows and cols swapped in its pattern?" : "";
    if (matched_ == 0) {
      throw InputError(studio_yaml + ": pattern: the studio's pattern is " + studio + " (rows x cols), but the " +
                       std::to_string(total) + " pattern detections of the session are " + what + hint);
    }
    report->notes.push_back(std::to_string(total) + " detections ignored: " + what + ", not the studio's " + studio +
                            " (rows x cols)" + hint);
  }

 private:
  static std::string Text(v1::PatternKind kind, int rows, int cols) {
    return PatternSizeText(rows, cols) + (kind == v1::PATTERN_KIND_CHESSBOARD          ? " chessboard"
                                          : kind == v1::PATTERN_KIND_ASYMMETRIC_CIRCLES ? " asymmetric circles"
                                                                                        : " unknown-kind pattern");
  }

  CalibrationPattern studio_;
  int matched_ = 0, swapped_ = 0;
  std::map<std::string, int> others_;
};

// One calibration-phase frame of one camera.
struct Frame {
  int64_t time_ns = 0;
  int camera = -1;
  bool has_pattern = false;
  v1::PatternDetection pattern;
};

// "0–9, 12, 15–16": ascending view indices as ranges.
std::string Ranges(const std::vector<int>& v) {
  std::string out;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    out += (out.empty() ? "" : ", ") + std::to_string(v[i]) + (j > i ? "–" + std::to_string(v[j]) : "");
    i = j + 1;
  }
  return out;
}

enum ViewState { kNoFrame = 0, kNotSeen = 1, kSeen = 2 };

// Per camera which views it took part in; notes for the cameras that missed some; cameras with no observation
// that missed views (a unit that joined late, restarted or never connected) are left out, not a failure.
void ApplyCoverage(const std::vector<std::vector<int>>& state, CalibrationData* data, SessionInputReport* report) {
  std::vector<int> keep(data->NumCameras(), -1);
  std::vector<CameraToCalibrate> kept;
  std::string missing_list;
  int cameras_missing = 0;
  for (int c = 0; c < data->NumCameras(); ++c) {
    ViewCoverage cov;
    cov.camera_id = data->cameras[c].id;
    for (int v = 0; v < data->NumViews(); ++v)
      (state[c][v] == kSeen ? cov.seen : state[c][v] == kNotSeen ? cov.not_seen : cov.no_frame).push_back(v);
    const int views = data->NumViews();
    if (!cov.no_frame.empty()) {
      ++cameras_missing;
      missing_list += (missing_list.empty() ? "" : ", ") + cov.camera_id + " " + std::to_string(cov.no_frame.size());
    }
    if (cov.seen.empty() && !cov.no_frame.empty()) {
      const std::string why =
          cov.no_frame.size() == static_cast<size_t>(views)
              ? "its unit sent no frame in the calibration phase (not connected)"
              : "it sent no frame for views " + Ranges(cov.no_frame) + " (its unit was not streaming then) and did " +
                    "not see the pattern in the " + std::to_string(cov.not_seen.size()) + " it sent";
      data->left_out.push_back({cov.camera_id, why});
      report->notes.push_back(CameraName(*data, c) + " left out of the calibration: " + why);
    } else {
      if (!cov.no_frame.empty())
        report->notes.push_back(CameraName(*data, c) + ": no frame for " + std::to_string(cov.no_frame.size()) +
                                " of " + std::to_string(views) + " views (" + Ranges(cov.no_frame) +
                                "): its unit was not streaming then (joined late or restarted); calibrated from the " +
                                std::to_string(cov.seen.size()) + " views it saw");
      keep[c] = static_cast<int>(kept.size());
      kept.push_back(data->cameras[c]);
    }
    data->coverage.push_back(std::move(cov));
  }
  if (cameras_missing > 0)
    report->missing = std::to_string(cameras_missing) + " of " + std::to_string(data->NumCameras()) +
                      " cameras sent no frame for some of the " + std::to_string(data->NumViews()) +
                      " views (" + missing_list + "): their units were not streaming then; each is calibrated from " +
                      "the views it saw" + (data->left_out.empty() ? "" : ", " + std::to_string(data->left_out.size()) +
                                                                         " left out that saw none");
  if (data->left_out.empty()) return;
  if (kept.empty()) throw InputError("no camera saw the pattern in the calibration phase: " + report->missing);
  std::vector<PatternObservation> observations;
  for (PatternObservation& o : data->observations) {
    if (keep[o.camera] < 0) continue;
    o.camera = keep[o.camera];
    observations.push_back(std::move(o));
  }
  data->observations = std::move(observations);
  data->cameras = std::move(kept);
}

// The floor view places the world with the cameras that saw it; when none did, one line says who missed it and why.
void PlaceWorld(int f, const std::vector<std::vector<int>>& state, const std::vector<std::string>& ids,
                CalibrationData* data, SessionInputReport* report) {
  if (f >= data->NumViews()) {
    throw InputError("floor view " + std::to_string(f) + " does not exist: the session has " +
                     std::to_string(data->NumViews()) + " calibration views");
  }
  std::string saw, no_frame;
  int not_seen = 0;
  for (size_t c = 0; c < state.size(); ++c) {
    if (state[c][f] == kSeen) saw += (saw.empty() ? "" : ", ") + ids[c];
    if (state[c][f] == kNotSeen) ++not_seen;
    if (state[c][f] == kNoFrame) no_frame += (no_frame.empty() ? "" : ", ") + ids[c];
  }
  if (saw.empty()) {
    throw InputError("the floor view (view " + std::to_string(f) + ") is seen by no camera: " +
                     std::to_string(not_seen) + " sent a frame for it without the pattern" +
                     (no_frame.empty() ? "" : ", and " + no_frame + " sent no frame (their units were not streaming then)") +
                     ": the world frame cannot be placed (show the floor view again while every unit streams, choose "
                     "another floor view with --floor-view, or calibrate without one: the world is then the first "
                     "camera's frame)");
  }
  if (!no_frame.empty())
    report->notes.push_back("the floor view (view " + std::to_string(f) + ") places the world with the cameras that saw "
                            "it (" + saw + "); " + no_frame + " sent no frame for it");
  data->world_reference = WorldReference{f, CalibrationPattern::FloorViewPose()};
}

}  // namespace

bool SessionInputOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (floor_view && *floor_view < 0) return fail("floor_view must be ≥ 0");
  if (!(default_sigma_px > 0) || !std::isfinite(default_sigma_px)) return fail("default_sigma_px must be > 0");
  if (!(view_gap_s > 0) || !std::isfinite(view_gap_s)) return fail("view_gap_s must be > 0");
  return detector.Check(why);
}

CalibrationData ReadSessionObservations(const session::SessionPaths& paths, const Studio& studio,
                                        const SessionInputOptions& options, SessionInputReport* report) {
  std::string why;
  if (!options.Check(&why)) throw InputError("calibration session options: " + why);
  CalibrationData data;
  std::map<std::string, int> camera_of_id;
  int principal = -1;
  for (const StudioCamera& cam : studio.cameras) {
    if (cam.role == CameraRole::kProbe) continue;
    camera_of_id[cam.id] = data.NumCameras();
    if (cam.role == CameraRole::kPrincipal) principal = data.NumCameras();
    data.cameras.push_back(
        {cam.id, cam.role, FromCameraModel(cam.intrinsics.model), cam.intrinsics.width, cam.intrinsics.height});
  }
  if (data.cameras.empty())
    throw InputError(paths.StudioYaml().string() + ": no witness or principal camera to calibrate");
  data.object_points = studio.pattern.ObjectPoints();

  // Unit → camera: the unit's hello names its camera; the studio's unit_id is the fallback.
  std::map<std::string, std::string> camera_of_unit;
  for (const StudioCamera& cam : studio.cameras) {
    if (!cam.unit_id.empty()) camera_of_unit[cam.unit_id] = cam.id;
  }
  session::SessionLogReader reader(paths);
  v1::SessionRecord record;
  std::vector<Frame> frames;
  bool in_calibration = false, saw_phase = false;
  std::map<std::string, int> ignored_units;
  OtherPatterns other_patterns(studio.pattern);
  while (reader.Next(&record)) {
    if (record.has_phase()) {
      if (record.phase().phase() == v1::PHASE_CALIBRATION) {
        in_calibration = record.phase().begin();
        saw_phase = true;
      }
      continue;
    }
    if (!record.has_envelope()) continue;
    const v1::Envelope& env = record.envelope();
    const std::string& unit = env.header().unit_id();
    if (env.has_hello()) {
      camera_of_unit[unit] = env.hello().camera_id();
      continue;
    }
    if (!env.has_features() || (saw_phase && !in_calibration)) continue;
    const auto unit_camera = camera_of_unit.find(unit);
    const auto camera =
        unit_camera == camera_of_unit.end() ? camera_of_id.end() : camera_of_id.find(unit_camera->second);
    if (camera == camera_of_id.end()) {
      ++ignored_units[unit];
      continue;
    }
    Frame f;
    f.time_ns = env.header().capture_timestamp_ns();
    f.camera = camera->second;
    f.has_pattern = env.features().has_pattern();
    if (f.has_pattern) {
      const v1::PatternDetection& p = env.features().pattern();
      if (!other_patterns.Matches(p)) {
        f.has_pattern = false;
      } else {
        f.pattern = p;
      }
    }
    frames.push_back(std::move(f));
  }
  report->log_summary = reader.Summary();
  for (const auto& [unit, n] : ignored_units) {
    report->notes.push_back("unit '" + unit + "': " + std::to_string(n) +
                            " frames ignored (its camera is not a witness or principal camera of the studio)");
  }
  other_patterns.Report(paths.StudioYaml().string(), report);
  if (frames.empty()) {
    throw InputError(paths.LogDir().string() + ": no FeatureFrame of the calibration phase in the session log (" +
                     report->log_summary + ")");
  }
  std::stable_sort(frames.begin(), frames.end(), [](const Frame& a, const Frame& b) { return a.time_ns < b.time_ns; });
  const int64_t gap_ns = static_cast<int64_t>(options.view_gap_s * 1e9);
  int view = -1;
  int64_t last = 0;
  bool principal_in_log = false;
  std::vector<std::vector<int>> state(data.NumCameras());  // per camera and view: ViewState
  for (const Frame& f : frames) {
    if (view < 0 || f.time_ns - last > gap_ns) {
      ++view;
      data.view_names.push_back("view_" + session::IndexText(view));
      for (std::vector<int>& s : state) s.push_back(kNoFrame);
    }
    last = f.time_ns;
    ++report->feature_frames;
    state[f.camera][view] = std::max(state[f.camera][view], f.has_pattern ? int{kSeen} : int{kNotSeen});
    if (!f.has_pattern) continue;
    ++report->detections;
    principal_in_log = principal_in_log || f.camera == principal;
    PatternObservation o;
    o.camera = f.camera;
    o.view = view;
    o.sigma_px = f.pattern.sigma_px() > 0 ? f.pattern.sigma_px() : options.default_sigma_px;
    const int n = f.pattern.xy_size() / 2;
    for (int i = 0; i < n; ++i) {
      o.image_points.emplace_back(f.pattern.xy(2 * i), f.pattern.xy(2 * i + 1));
      o.point_ids.push_back(f.pattern.point_index_size() == 0 ? i : static_cast<int>(f.pattern.point_index(i)));
    }
    // A second detection of the same camera in one view (a unit that sent two frames): keep the first.
    bool duplicate = false;
    for (const PatternObservation& other : data.observations)
      duplicate = duplicate || (other.camera == o.camera && other.view == o.view);
    if (duplicate) {
      report->notes.push_back(CameraName(data, o.camera) + ": a second detection in " + ViewName(data, view) +
                              " ignored");
      continue;
    }
    data.observations.push_back(std::move(o));
  }
  report->views = data.NumViews();

  // The principal camera's images, when its detections are not in the log.
  if (principal >= 0 && !principal_in_log) {
    const std::string& id = data.cameras[principal].id;
    for (int v = 0; v < data.NumViews(); ++v) {
      const std::filesystem::path path = paths.CalibImage(id, v);
      std::error_code ec;
      if (!std::filesystem::exists(path, ec)) continue;
      const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      if (image.empty()) throw InputError(InputLocation{path.string(), 0, ""}, "cannot read the image");
      ++report->images;
      const PatternDetection d = DetectPattern(image, studio.pattern, options.detector);
      state[principal][v] = d.found ? kSeen : kNotSeen;
      if (!d.found) {
        report->notes.push_back(path.filename().string() + ": " + d.message);
        continue;
      }
      ++report->image_detections;
      PatternObservation o;
      o.camera = principal;
      o.view = v;
      o.image_points = d.image_points;
      o.point_ids = d.point_ids;
      o.sigma_px = options.default_sigma_px;
      data.observations.push_back(std::move(o));
    }
  }

  std::vector<std::string> ids;
  for (const CameraToCalibrate& c : data.cameras) ids.push_back(c.id);
  if (options.floor_view) PlaceWorld(*options.floor_view, state, ids, &data, report);
  ApplyCoverage(state, &data, report);
  return data;
}

}  // namespace lightcap::calib
