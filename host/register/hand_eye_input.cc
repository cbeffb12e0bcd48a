// Hand-eye calibration's input (docs/registration.md "Hand-eye session data"): the hand-eye phase of the session
// log and the witnesses' mean view of the pattern in it, the station list, each station's marker window and the
// probe's view of the pattern (points file, or detected in the station's image, circle centroids corrected).
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <map>

#include "common/base/error.h"
#include "common/session/handeye_files.h"
#include "common/session/probe_files.h"
#include "common/session/session_log.h"
#include "host/register/hand_eye.h"
#include "host/register/hand_eye_pnp.h"

namespace lightcap::host {
namespace {

std::string LogName(const session::SessionPaths& paths) { return paths.LogDir().string(); }

// One pass over the log: the hand-eye phase, and the complete pattern detections of the witness units inside it,
// averaged per camera (*in's witness_pattern). InputError when the phase or the witnesses' view of it is missing.
void ReadWitnessPattern(const session::SessionPaths& paths, const HandEyeOptions& options, HandEyeInput* in_ptr) {
  HandEyeInput& in = *in_ptr;
  const std::vector<reg::WitnessCamera>& witnesses = in.witnesses;
  const int num_points = in.pattern.rows * in.pattern.cols;
  std::map<std::string, int> camera_of_unit;
  std::map<std::string, int> camera_of_id;
  for (std::size_t c = 0; c < witnesses.size(); ++c) {
    camera_of_id[witnesses[c].id] = static_cast<int>(c);
    if (!witnesses[c].unit_id.empty()) camera_of_unit[witnesses[c].unit_id] = static_cast<int>(c);
  }
  std::vector<std::vector<Eigen::Vector2d>> sum(
      witnesses.size(), std::vector<Eigen::Vector2d>(static_cast<std::size_t>(num_points), Eigen::Vector2d::Zero()));
  std::vector<int> frames(witnesses.size(), 0);
  std::vector<double> sigma_sum(witnesses.size(), 0.0);
  bool begun = false, ended = false;
  session::SessionLogReader reader(paths);
  v1::SessionRecord record;
  while (reader.Next(&record)) {
    if (record.has_phase() && record.phase().phase() == v1::PHASE_HAND_EYE) {
      if (record.phase().begin() && !ended) begun = true;
      if (!record.phase().begin() && begun) ended = true;
      continue;
    }
    if (!record.has_envelope()) continue;
    const v1::Envelope& env = record.envelope();
    const std::string& unit = env.header().unit_id();
    if (env.has_hello()) {
      const auto it = camera_of_id.find(env.hello().camera_id());
      if (it != camera_of_id.end()) camera_of_unit[unit] = it->second;
      continue;
    }
    if (!begun || ended || !env.has_features() || !env.features().has_pattern()) continue;
    const v1::PatternDetection& p = env.features().pattern();
    const auto cam = camera_of_unit.find(unit);
    if (cam == camera_of_unit.end() || p.point_index_size() != 0 || p.xy_size() != 2 * num_points ||
        static_cast<int>(p.rows()) != in.pattern.rows || static_cast<int>(p.cols()) != in.pattern.cols) {
      continue;
    }
    const std::size_t c = static_cast<std::size_t>(cam->second);
    bool finite = true;
    for (const double v : p.xy()) finite = finite && std::isfinite(v);
    if (!finite) continue;
    for (int k = 0; k < num_points; ++k)
      sum[c][static_cast<std::size_t>(k)] += Eigen::Vector2d(p.xy(2 * k), p.xy(2 * k + 1));
    sigma_sum[c] += p.sigma_px() > 0 && std::isfinite(p.sigma_px()) ? p.sigma_px() : options.default_pattern_sigma_px;
    ++frames[c];
  }
  if (!begun) {
    throw InputError(LogName(paths) + ": no hand-eye phase (PHASE_HAND_EYE) in the session log: record one (docs/" +
                     "registration.md \"Hand-eye session data\")");
  }
  for (std::size_t c = 0; c < witnesses.size(); ++c) {
    if (frames[c] == 0) continue;
    WitnessPatternView v;
    v.camera = static_cast<int>(c);
    v.frames = frames[c];
    v.sigma_px = sigma_sum[c] / frames[c] / std::sqrt(static_cast<double>(frames[c]));
    for (const Eigen::Vector2d& s : sum[c]) v.uv_px.push_back(s / frames[c]);
    in.witness_pattern.push_back(std::move(v));
  }
  if (in.witness_pattern.empty()) {
    throw InputError(LogName(paths) + ": the pattern is not seen by the witness cameras in the hand-eye phase (no " +
                     "complete pattern detection of a calibrated witness camera)");
  }
}

// One station: its marker window, and the probe's view of the pattern (the points file's entry, or the pattern
// detected in its image; a missing image or no pattern is the station's problem, an unreadable one an InputError).
HandEyeStationInput ReadStation(const session::SessionPaths& paths, const HandEyeInput& in,
                                const HandEyeOptions& options, const reg::MarkerLog& markers,
                                const session::ProbeCapture& c, bool from_images,
                                const std::map<int, session::HandEyeCapturePoints>& points_of) {
  std::error_code ec;
  HandEyeStationInput s;
  s.index = c.probe_index;
  s.capture_timestamp_ns = c.capture_timestamp_ns;
  s.markers = markers.Window(c.capture_timestamp_ns, options.window_s);
  if (from_images) {
    s.image_file = session::SessionPaths::RelativeHandEyeImage(c.probe_index);
    const std::filesystem::path path = paths.root() / s.image_file;
    const std::string name = "station " + std::to_string(c.probe_index) + ": " + path.string() + ": ";
    if (!std::filesystem::exists(path, ec)) {
      s.problem = name + "missing";
    } else {
      const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      if (image.empty()) throw InputError(InputLocation{path.string(), 0, ""}, "cannot read the image");
      const PatternDetection d = DetectPattern(image, in.pattern, options.detector);
      s.method = d.method;
      if (d.found) {
        s.probe_px = d.image_points;
        s.point_ids = d.point_ids;
        s.probe_sigma_px = options.default_pattern_sigma_px;
        if (options.correct_circle_centroids && in.pattern.kind == PatternKind::kAsymmetricCircles &&
            !CorrectCircleCentroids(in.probe_intrinsics, in.pattern, s.point_ids, &s.probe_px)) {
          s.problem = name + "the detected board gives no pose (fisheye PnP failed)";
          s.probe_px.clear();
          s.point_ids.clear();
        }
      } else {
        s.problem = name + d.message;
      }
    }
  } else if (const auto it = points_of.find(c.probe_index); it != points_of.end()) {
    s.probe_px = it->second.points;
    s.point_ids = it->second.point_ids;
    s.probe_sigma_px = it->second.sigma_px > 0 ? it->second.sigma_px : options.default_pattern_sigma_px;
  }
  return s;
}

}  // namespace

HandEyeInput ReadHandEyeInput(const session::SessionPaths& paths, const Studio& studio,
                              const std::vector<reg::WitnessCamera>& witnesses, const HandEyeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw InputError("handeye options: " + why);
  HandEyeInput in;
  if (!studio.rig) throw InputError(InputLocation{paths.StudioYaml().string(), 0, "rig"}, "the studio has no rig");
  in.rig = *studio.rig;
  in.pattern = studio.pattern;
  const std::vector<const StudioCamera*> probes = studio.CamerasWithRole(CameraRole::kProbe);
  if (probes.empty() || !probes.front()->HasIntrinsicParams()) {
    throw InputError(InputLocation{paths.StudioYaml().string(), 0, "cameras"},
                     "the hand-eye calibration needs the probe camera with its intrinsic params");
  }
  in.probe_id = probes.front()->id;
  in.probe_intrinsics = probes.front()->intrinsics;
  in.witnesses = witnesses;
  const int num_points = in.pattern.rows * in.pattern.cols;
  ReadWitnessPattern(paths, options, &in);

  std::error_code ec;
  if (!std::filesystem::exists(paths.HandEyeCapturesYaml(), ec)) {
    throw InputError(paths.HandEyeCapturesYaml().string() + ": missing: the hand-eye phase has no station list");
  }
  const session::ProbeCaptures stations = session::ReadProbeCaptures(paths.HandEyeCapturesYaml());
  if (stations.captures.empty()) {
    throw InputError(InputLocation{paths.HandEyeCapturesYaml().string(), 0, "captures"}, "no hand-eye station");
  }
  // The probe's view of the pattern: the points file (simulated features level) or every station's image.
  std::map<int, session::HandEyeCapturePoints> points_of;
  const bool from_images = !std::filesystem::exists(paths.HandEyePointsYaml(), ec);
  if (!from_images) {
    const session::HandEyePoints points = session::ReadHandEyePoints(paths.HandEyePointsYaml(), num_points);
    if (points.camera_id != in.probe_id) {
      throw InputError(InputLocation{paths.HandEyePointsYaml().string(), 0, "camera"},
                       "'" + points.camera_id + "' is not the studio's probe camera '" + in.probe_id + "'");
    }
    for (const session::HandEyeCapturePoints& c : points.captures) points_of[c.index] = c;
  } else {
    bool any_image = false;
    for (const session::ProbeCapture& c : stations.captures) {
      any_image = any_image || std::filesystem::exists(
                                   paths.root() / session::SessionPaths::RelativeHandEyeImage(c.probe_index), ec);
    }
    if (!any_image) {
      throw InputError(paths.HandEyePointsYaml().string() +
                       ": missing, and no station image handeye/capture_NNNN.png either: the probe's view of the "
                       "pattern is needed");
    }
  }
  const reg::MarkerLog markers(paths, witnesses, options.default_marker_sigma_px);
  for (const session::ProbeCapture& c : stations.captures)
    in.stations.push_back(ReadStation(paths, in, options, markers, c, from_images, points_of));
  return in;
}

}  // namespace lightcap::host
