// Features level: witness and principal unit streams, phases, probe captures and blobs from the true studio.
#include "sim/features.h"

#include <algorithm>
#include <numeric>

#include "common/wire/envelope.h"
#include "common/wire/pattern_wire.h"
#include "sim/observation.h"
#include "sim/streams.h"

namespace lightcap::sim {
namespace {

// One message a unit produced, before sequence numbers are assigned.
struct UnitMessage {
  int64_t true_ns = 0;
  v1::Envelope envelope;
};

// Records of the whole log, sorted by host time at the end (ties keep insertion order).
class LogBuilder {
 public:
  void Add(int64_t host_ns, v1::SessionRecord record) {
    record.set_host_timestamp_ns(host_ns);
    events_.push_back({host_ns, events_.size(), std::move(record)});
  }
  std::vector<v1::SessionRecord> TakeSorted() {
    std::sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) {
      return a.host_ns != b.host_ns ? a.host_ns < b.host_ns : a.order < b.order;
    });
    std::vector<v1::SessionRecord> out;
    out.reserve(events_.size());
    for (Event& e : events_) out.push_back(std::move(e.record));
    return out;
  }

 private:
  struct Event {
    int64_t host_ns;
    std::size_t order;
    v1::SessionRecord record;
  };
  std::vector<Event> events_;
};

v1::Mode ModeAt(const Scenario& s, const Timeline& t, int64_t true_ns) {
  if (true_ns >= t.calibration_begin_ns && true_ns <= t.calibration_end_ns) return v1::MODE_CALIBRATION;
  if (s.probing && true_ns >= t.probing_begin_ns && true_ns <= t.probing_end_ns) return v1::MODE_TRACKING;
  // The hand-eye phase: the pattern and the rig's markers on every frame.
  if (s.hand_eye && true_ns >= t.hand_eye_begin_ns && true_ns <= t.hand_eye_end_ns) return v1::MODE_CALIBRATION;
  return v1::MODE_IDLE;
}

void FillFrame(const session::TruthCamera& cam, int64_t frame_index, v1::FeatureFrame* frame) {
  frame->set_frame_index(static_cast<uint64_t>(frame_index));
  frame->mutable_image_size()->set_width(static_cast<uint32_t>(cam.intrinsics.width));
  frame->mutable_image_size()->set_height(static_cast<uint32_t>(cam.intrinsics.height));
  frame->set_exposure_us(10000.0);
  frame->set_analogue_gain(1.0);
}

// A complete pattern detection: the noise-free points plus noise.pattern_px, in object-point order.
void FillPattern(const Scenario& s, const std::vector<Eigen::Vector2d>& points, Rng& noise,
                 v1::PatternDetection* detection) {
  const CalibrationPattern& pattern = s.studio.pattern;
  detection->set_kind(wire::WirePatternKind(pattern.kind));
  detection->set_rows(static_cast<uint32_t>(pattern.rows));
  detection->set_cols(static_cast<uint32_t>(pattern.cols));
  detection->set_sigma_px(s.noise.pattern_px);
  for (const Eigen::Vector2d& uv : points) {
    detection->add_xy(uv.x() + s.noise.pattern_px * noise.Normal());
    detection->add_xy(uv.y() + s.noise.pattern_px * noise.Normal());
  }
}

// The pattern frames of one unit (witness or principal pseudo-unit), one per calibration view.
void AddPatternFrames(const Scenario& s, const GeneratedStudio& g, const session::TruthCamera& cam, bool principal,
                      const std::string& unit_id, std::vector<UnitMessage>* out, SimulatedFeatures* stats) {
  Rng noise = StreamRng(s.seed, "noise/pattern/" + unit_id);
  Rng dropout = StreamRng(s.seed, "dropout/pattern/" + unit_id);
  const CalibrationPattern& pattern = g.truth.pattern;
  for (const session::TruthView& view : g.truth.views) {
    UnitMessage m;
    m.true_ns = view.timestamp_ns;
    v1::FeatureFrame* frame = m.envelope.mutable_features();
    FillFrame(cam, principal ? view.index : g.timeline.view_frames[static_cast<std::size_t>(view.index)], frame);
    const std::optional<std::vector<Eigen::Vector2d>> points = ObservePattern(
        cam.intrinsics, *cam.T_world_cam, pattern, view.T_world_pattern, s.calibration.max_view_angle_rad);
    if (points && !Bernoulli(dropout, s.noise.pattern_dropout)) {
      FillPattern(s, *points, noise, frame->mutable_pattern());
      ++stats->pattern_detections;
    }
    out->push_back(std::move(m));
  }
}

// Where the rig stands still and what else the frames of a phase show.
struct StillPhase {
  const std::vector<session::TruthProbe>* stills = nullptr;  // probe captures or hand-eye stations
  std::string stream;                                        // noise stream infix: "" or "handeye/"
  bool stream_transit = true;
  const Rigid3d* T_world_pattern = nullptr;  // the standing pattern of the hand-eye phase; nullptr = none
};

// The frames of one witness unit over a phase with still windows: the rig's markers, and the standing pattern.
void AddMarkerFrames(const Scenario& s, const GeneratedStudio& g, const session::TruthCamera& cam,
                     const StillPhase& phase, std::vector<UnitMessage>* out, SimulatedFeatures* stats) {
  const std::vector<session::TruthProbe>& stills = *phase.stills;
  if (stills.empty()) return;
  Rng noise = StreamRng(s.seed, "noise/" + phase.stream + "marker/" + cam.unit_id);
  Rng dropout = StreamRng(s.seed, "dropout/" + phase.stream + "marker/" + cam.unit_id);
  Rng pattern_noise = StreamRng(s.seed, "noise/" + phase.stream + "pattern/" + cam.unit_id);
  Rng pattern_dropout = StreamRng(s.seed, "dropout/" + phase.stream + "pattern/" + cam.unit_id);
  std::optional<std::vector<Eigen::Vector2d>> pattern_points;
  if (phase.T_world_pattern != nullptr) {
    pattern_points = ObservePattern(cam.intrinsics, *cam.T_world_cam, s.studio.pattern, *phase.T_world_pattern,
                                    s.calibration.max_view_angle_rad);
  }
  const Timeline& t = g.timeline;
  const int64_t first = (stills.front().window_begin_ns - t.start_ns + t.frame_period_ns - 1) / t.frame_period_ns;
  const int64_t last = (stills.back().window_end_ns - t.start_ns) / t.frame_period_ns;
  const Rig& rig = *s.studio.rig;
  for (int64_t n = first; n <= last; ++n) {
    const int64_t true_ns = t.FrameTime(n);
    bool moving = false;
    const Rigid3d T_world_rig = RigPoseAt(stills, true_ns, &moving);
    if (moving && !phase.stream_transit) continue;
    UnitMessage m;
    m.true_ns = true_ns;
    v1::FeatureFrame* frame = m.envelope.mutable_features();
    FillFrame(cam, n, frame);
    if (pattern_points && !Bernoulli(pattern_dropout, s.noise.pattern_dropout)) {
      FillPattern(s, *pattern_points, pattern_noise, frame->mutable_pattern());
      ++stats->pattern_detections;
    }
    struct Detection {
      const RigMarker* marker;
      Eigen::Vector2d uv;
      double area_px;
    };
    std::vector<Detection> detections;
    for (const RigMarker& marker : rig.markers) {
      const std::optional<MarkerObservation> obs =
          ObserveMarker(cam.intrinsics, *cam.T_world_cam, T_world_rig * marker.position_rig_m, marker.diameter_m);
      if (!obs || Bernoulli(dropout, s.noise.marker_dropout)) continue;
      // What a detector measures: the silhouette's centroid, not the centre's projection.
      const Eigen::Vector2d noisy(obs->centroid_px.x() + s.noise.marker_px * noise.Normal(),
                                  obs->centroid_px.y() + s.noise.marker_px * noise.Normal());
      detections.push_back({&marker, noisy, obs->area_px});
    }
    // A detector reports blobs in raster order, not in the rig's order.
    std::stable_sort(detections.begin(), detections.end(), [](const Detection& a, const Detection& b) {
      return a.uv.y() != b.uv.y() ? a.uv.y() < b.uv.y() : a.uv.x() < b.uv.x();
    });
    for (const Detection& d : detections) {
      v1::MarkerDetection* md = frame->add_markers();
      md->set_color_class(d.marker->color_class);
      md->set_x(d.uv.x());
      md->set_y(d.uv.y());
      md->set_area_px(d.area_px);
      md->set_quality(1.0);
      md->set_sigma_px(s.noise.marker_px);
    }
    stats->marker_detections += detections.size();
    stats->moving_frames += moving ? 1 : 0;
    out->push_back(std::move(m));
  }
}

// Hello, heartbeats and frames of one unit: sequence numbers, headers, losses, then into the log.
void AddUnit(const Scenario& s, const GeneratedStudio& g, const session::TruthCamera& cam, bool principal,
             LogBuilder* log, SimulatedFeatures* stats) {
  const std::string unit_id = principal ? std::string(session::kPrincipalPseudoUnitId) : cam.unit_id;
  const Timeline& t = g.timeline;
  std::vector<UnitMessage> messages;
  UnitMessage hello;
  hello.true_ns = t.start_ns;
  v1::UnitHello* h = hello.envelope.mutable_hello();
  h->set_camera_id(cam.id);
  h->set_software_version(LIGHTCAP_VERSION);
  h->set_hostname(unit_id);
  h->set_source_kind(principal ? "files" : "synthetic");
  h->set_source_detail("lightcap simulate " + s.name);
  h->mutable_image_size()->set_width(static_cast<uint32_t>(cam.intrinsics.width));
  h->mutable_image_size()->set_height(static_cast<uint32_t>(cam.intrinsics.height));
  h->set_nominal_fps(principal ? 0.0 : s.fps);
  h->set_mode(v1::MODE_IDLE);
  h->set_architecture("aarch64");
  messages.push_back(std::move(hello));
  AddPatternFrames(s, g, cam, principal, unit_id, &messages, stats);
  if (!principal && s.probing) {
    AddMarkerFrames(s, g, cam, StillPhase{&g.truth.probes, "", s.probing->stream_transit, nullptr}, &messages, stats);
  }
  if (!principal && g.truth.hand_eye) {
    const session::TruthHandEye& hand_eye = *g.truth.hand_eye;
    AddMarkerFrames(s, g, cam, StillPhase{&hand_eye.stations, "handeye/", true, &hand_eye.T_world_pattern}, &messages,
                    stats);
  }
  if (!principal && s.heartbeat_interval_s > 0.0) {
    const int64_t interval_ns = std::max<int64_t>(1, std::llround(s.heartbeat_interval_s * 1e9));
    // Half a frame period off the frame clock, so that no heartbeat shares a capture time with a frame.
    for (int64_t when = t.start_ns + interval_ns + t.frame_period_ns / 2; when <= t.end_ns; when += interval_ns) {
      UnitMessage beat;
      beat.true_ns = when;
      beat.envelope.mutable_heartbeat();
      messages.push_back(std::move(beat));
    }
  }
  std::stable_sort(messages.begin(), messages.end(),
                   [](const UnitMessage& a, const UnitMessage& b) { return a.true_ns < b.true_ns; });

  Rng boot = StreamRng(s.seed, "boot/" + unit_id);
  const uint64_t boot_id = boot.NextU64() | 1u;  // non-zero
  Rng loss = StreamRng(s.seed, "loss/" + unit_id);
  uint64_t sequence = 0;
  uint64_t frames = 0;
  for (UnitMessage& m : messages) {
    v1::Header* header = m.envelope.mutable_header();
    header->set_schema_version(wire::kSchemaVersion);
    header->set_unit_id(unit_id);
    header->set_boot_id(boot_id);
    header->set_sequence(++sequence);
    const int64_t unit_ns = m.true_ns + cam.clock_offset_ns;
    header->set_capture_timestamp_ns(unit_ns);
    header->set_send_timestamp_ns(unit_ns + kSimulatedLatencyNs / 2);
    if (m.envelope.has_heartbeat()) {
      v1::Heartbeat* beat = m.envelope.mutable_heartbeat();
      beat->set_mode(ModeAt(s, t, m.true_ns));
      beat->set_uptime_s(static_cast<double>(m.true_ns - t.start_ns) * 1e-9);
      v1::UnitStats* st = beat->mutable_stats();
      st->set_frames_captured(static_cast<uint64_t>((m.true_ns - t.start_ns) / t.frame_period_ns));
      st->set_frames_processed(frames);
      st->set_messages_sent(sequence - 1);
      st->set_fps(s.fps);
    }
    if (m.envelope.has_features()) {
      ++frames;
      ++stats->feature_frames;
      if (Bernoulli(loss, s.noise.message_loss)) {
        ++stats->lost_messages;
        continue;
      }
    }
    v1::SessionRecord record;
    *record.mutable_envelope() = std::move(m.envelope);
    log->Add(m.true_ns + kSimulatedLatencyNs, std::move(record));
  }
}

void AddPhase(LogBuilder* log, int64_t host_ns, v1::Phase phase, bool begin) {
  v1::SessionRecord record;
  record.mutable_phase()->set_phase(phase);
  record.mutable_phase()->set_begin(begin);
  log->Add(host_ns, std::move(record));
}

void AddBlobs(const Scenario& s, const session::Truth& truth, const session::TruthCamera& probe_camera,
              SimulatedFeatures* out) {
  out->blobs.camera_id = probe_camera.id;
  const double saturation = s.probe_exposure.SaturationRadiance();
  for (const session::TruthProbe& probe : truth.probes) {
    std::vector<std::pair<session::ProbeBlob, std::string>> blobs;
    for (const session::TruthLamp& lamp : truth.lamps) {
      const std::optional<LampObservation> obs = ObserveLamp(probe_camera.intrinsics, probe.T_world_probe, lamp,
                                                             truth.radiometric_alpha, s.probe_max_field_angle_rad);
      if (!obs) continue;
      Rng rng = StreamRng(s.seed, "noise/blob/" + std::to_string(probe.index) + "/" + lamp.id);
      if (Bernoulli(rng, s.noise.blob_dropout)) continue;
      session::ProbeBlob blob;
      blob.centroid_px = obs->centre_px + s.noise.blob_centroid_px * Eigen::Vector2d(rng.Normal(), rng.Normal());
      blob.brightness_sum = std::max(0.0, obs->brightness * (1.0 + s.noise.blob_brightness_rel * rng.Normal()));
      blob.area_px = obs->area_px;
      blob.saturated = obs->brightness / obs->area_px > saturation;
      blobs.emplace_back(blob, lamp.id);
    }
    std::stable_sort(blobs.begin(), blobs.end(), [](const auto& a, const auto& b) {
      const Eigen::Vector2d& p = a.first.centroid_px;
      const Eigen::Vector2d& q = b.first.centroid_px;
      return p.y() != q.y() ? p.y() < q.y() : p.x() < q.x();
    });
    session::ProbeBlobList list;
    list.probe_index = probe.index;
    std::vector<std::string> lamps;
    for (auto& [blob, lamp_id] : blobs) {
      list.blobs.push_back(blob);
      lamps.push_back(lamp_id);
    }
    out->blobs.probes.push_back(std::move(list));
    out->blob_lamps.push_back(std::move(lamps));
  }
}

// The probe camera's noisy view of the standing pattern at every station that sees it whole.
void AddHandEyePoints(const Scenario& s, const session::TruthHandEye& h, const session::TruthCamera& probe_camera,
                      SimulatedFeatures* out) {
  out->handeye_points.camera_id = probe_camera.id;
  for (std::size_t i = 0; i < h.stations.size(); ++i) {
    if (!h.probe_sees_pattern[i]) continue;
    const session::TruthProbe& station = h.stations[i];
    const std::optional<std::vector<Eigen::Vector2d>> points =
        ObservePattern(probe_camera.intrinsics, station.T_world_probe, s.studio.pattern, h.T_world_pattern,
                       s.calibration.max_view_angle_rad);
    Rng rng = StreamRng(s.seed, "noise/handeye/probe/" + std::to_string(station.index));
    session::HandEyeCapturePoints capture;
    capture.index = station.index;
    capture.sigma_px = s.noise.pattern_px;
    for (std::size_t k = 0; k < points->size(); ++k) {
      const Eigen::Vector2d& uv = (*points)[k];
      const double x = uv.x() + s.noise.pattern_px * rng.Normal();
      const double y = uv.y() + s.noise.pattern_px * rng.Normal();
      capture.points.emplace_back(x, y);
      capture.point_ids.push_back(static_cast<int>(k));
    }
    out->handeye_points.captures.push_back(std::move(capture));
  }
}

}  // namespace

Rigid3d RigPoseAt(const session::Truth& truth, int64_t t_ns, bool* moving) {
  return RigPoseAt(truth.probes, t_ns, moving);
}

Rigid3d RigPoseAt(const std::vector<session::TruthProbe>& probes, int64_t t_ns, bool* moving) {
  *moving = false;
  // The first capture whose window begins after t: t lies in window i − 1 or in the transit before window i.
  const auto next = std::upper_bound(probes.begin(), probes.end(), t_ns,
                                     [](int64_t t, const session::TruthProbe& p) { return t < p.window_begin_ns; });
  if (next == probes.begin()) return probes.front().T_world_rig;
  const session::TruthProbe& prev = *(next - 1);
  if (t_ns <= prev.window_end_ns || next == probes.end()) return prev.T_world_rig;
  *moving = true;
  const double s =
      static_cast<double>(t_ns - prev.window_end_ns) / static_cast<double>(next->window_begin_ns - prev.window_end_ns);
  const double smooth = s * s * (3.0 - 2.0 * s);
  return Rigid3d(prev.T_world_rig.rotation.slerp(smooth, next->T_world_rig.rotation),
                 (1.0 - smooth) * prev.T_world_rig.translation + smooth * next->T_world_rig.translation);
}

SimulatedFeatures SimulateFeatures(const Scenario& s, const GeneratedStudio& g, session::SimulationLevel level,
                                   const std::vector<ProbeCaptureFiles>& capture_files) {
  SimulatedFeatures out;
  LogBuilder log;
  const Timeline& t = g.timeline;
  AddPhase(&log, t.calibration_begin_ns, v1::PHASE_CALIBRATION, true);
  AddPhase(&log, t.calibration_end_ns, v1::PHASE_CALIBRATION, false);
  if (s.probing) {
    AddPhase(&log, t.probing_begin_ns - kSimulatedLatencyNs, v1::PHASE_PROBING, true);
    AddPhase(&log, t.probing_end_ns, v1::PHASE_PROBING, false);
  }
  const session::TruthCamera* probe_camera = nullptr;
  for (const session::TruthCamera& cam : g.truth.cameras) {
    if (cam.role == CameraRole::kWitness) AddUnit(s, g, cam, /*principal=*/false, &log, &out);
    if (cam.role == CameraRole::kPrincipal && level == session::SimulationLevel::kFeatures) {
      AddUnit(s, g, cam, /*principal=*/true, &log, &out);
    }
    if (cam.role == CameraRole::kProbe) probe_camera = &cam;
  }
  for (const session::TruthProbe& probe : g.truth.probes) {
    v1::SessionRecord record;
    v1::ProbeCaptureEvent* event = record.mutable_probe_capture();
    event->set_probe_index(static_cast<uint32_t>(probe.index));
    event->set_capture_timestamp_ns(probe.capture_timestamp_ns);
    if (static_cast<std::size_t>(probe.index) < capture_files.size()) {
      const ProbeCaptureFiles& files = capture_files[static_cast<std::size_t>(probe.index)];
      for (const std::string& f : files.image_files) event->add_image_files(f);
      for (const double e : files.exposure_times_s) event->add_exposure_times_s(e);
    }
    log.Add(probe.capture_timestamp_ns, std::move(record));
  }
  if (g.truth.hand_eye) {
    AddPhase(&log, t.hand_eye_begin_ns - kSimulatedLatencyNs, v1::PHASE_HAND_EYE, true);
    AddPhase(&log, t.hand_eye_end_ns, v1::PHASE_HAND_EYE, false);
    for (const session::TruthProbe& station : g.truth.hand_eye->stations) {
      v1::SessionRecord record;
      v1::ProbeCaptureEvent* event = record.mutable_probe_capture();
      event->set_probe_index(static_cast<uint32_t>(station.index));
      event->set_capture_timestamp_ns(station.capture_timestamp_ns);
      event->set_purpose(v1::CAPTURE_HAND_EYE);
      if (level == session::SimulationLevel::kImages) {
        event->add_image_files(session::SessionPaths::RelativeHandEyeImage(station.index));
      }
      log.Add(station.capture_timestamp_ns, std::move(record));
    }
  }
  if (level == session::SimulationLevel::kFeatures && probe_camera != nullptr)
    AddBlobs(s, g.truth, *probe_camera, &out);
  if (level == session::SimulationLevel::kFeatures && probe_camera != nullptr && g.truth.hand_eye)
    AddHandEyePoints(s, *g.truth.hand_eye, *probe_camera, &out);
  out.records = log.TakeSorted();
  return out;
}

}  // namespace lightcap::sim
