// The true studio of a scenario: cameras, calibration views, probe path, lamps, timeline, visibility, warnings.
#include "sim/studio_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/geometry/rotation.h"
#include "sim/observation.h"
#include "sim/streams.h"
#include "sim/studio_pose.h"

namespace lightcap::sim {
namespace {

constexpr int64_t kNsPerSecond = 1000000000;
// Draws per generated view before settling for the best candidate; at ~25 % acceptance (a board facing one
// camera of a ring) the chance that 200 draws all fail is below 1e-24.
constexpr int kMaxViewDraws = 200;
// A generated board must stay this far above the floor (metres).
constexpr double kMinBoardHeightM = 0.02;
// Markers a witness camera must see for the rig to count as seen by it (3 fix a rigid pose).
constexpr int kMinMarkersForRig = 3;

int64_t Seconds(double s) { return std::llround(s * 1e9); }

Eigen::Vector3d UniformInBox(Rng& rng, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return Eigen::Vector3d(UniformIn(rng, lo.x(), hi.x()), UniformIn(rng, lo.y(), hi.y()),
                         UniformIn(rng, lo.z(), hi.z()));
}

std::string CountText(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string Join(const std::vector<std::string>& ids) {
  std::string out;
  for (const std::string& id : ids) out += (out.empty() ? "" : ", ") + id;
  return out;
}

std::vector<session::TruthCamera> MakeCameras(const Scenario& s) {
  std::vector<session::TruthCamera> cameras;
  if (s.witness_ring) {
    const WitnessRing& ring = *s.witness_ring;
    const Eigen::Vector2d semi_axes = 0.5 * ring.set_size_m + Eigen::Vector2d::Constant(ring.margin_m);
    for (int i = 0; i < ring.count; ++i) {
      const double azimuth = ring.start_azimuth_rad + 2.0 * std::numbers::pi * i / ring.count;
      const Eigen::Vector3d position(ring.centre_m.x() + semi_axes.x() * std::cos(azimuth),
                                     ring.centre_m.y() + semi_axes.y() * std::sin(azimuth), ring.height_m);
      session::TruthCamera cam;
      cam.id = ring.CameraId(i);
      cam.role = CameraRole::kWitness;
      cam.unit_id = ring.unit_id_prefix + cam.id;
      cam.intrinsics = ring.intrinsics;
      cam.T_world_cam = LookAtPose(position, ring.look_at_m);
      cameras.push_back(std::move(cam));
    }
  }
  for (const StudioCamera& sc : s.studio.cameras) {
    session::TruthCamera cam;
    cam.id = sc.id;
    cam.role = sc.role;
    cam.unit_id = sc.unit_id;
    cam.intrinsics = sc.intrinsics;
    if (sc.T_world_cam) cam.T_world_cam = ToRigid3d(*sc.T_world_cam);
    for (const CameraPlacement& p : s.placements) {
      if (p.camera_id == sc.id) cam.T_world_cam = LookAtPose(p.position_m, p.look_at_m, p.roll_rad);
    }
    cameras.push_back(std::move(cam));
  }
  for (session::TruthCamera& cam : cameras) {
    if (cam.role != CameraRole::kWitness || s.noise.clock_offset_ns == 0.0) continue;
    Rng rng = StreamRng(s.seed, "clock/" + cam.unit_id);
    cam.clock_offset_ns = std::llround(s.noise.clock_offset_ns * rng.Normal());
  }
  return cameras;
}

// Cameras that observe the pattern: witnesses and the principal.
std::vector<const session::TruthCamera*> PatternCameras(const std::vector<session::TruthCamera>& cameras) {
  std::vector<const session::TruthCamera*> out;
  for (const session::TruthCamera& c : cameras) {
    if (c.role != CameraRole::kProbe) out.push_back(&c);
  }
  return out;
}

std::vector<std::string> SeenBy(const std::vector<const session::TruthCamera*>& cameras,
                                const CalibrationPattern& pattern, const Rigid3d& T_world_pattern,
                                double max_view_angle_rad) {
  std::vector<std::string> ids;
  for (const session::TruthCamera* c : cameras) {
    if (ObservePattern(c->intrinsics, *c->T_world_cam, pattern, T_world_pattern, max_view_angle_rad))
      ids.push_back(c->id);
  }
  return ids;
}

// One generated view facing `target` (see docs/formats.md "Calibration", generate).
Rigid3d DrawView(const Scenario& s, const ViewGenerator& g, const std::vector<const session::TruthCamera*>& cameras,
                 const session::TruthCamera& target, const Eigen::Vector3d& centre_pattern, Rng& rng, int view_index,
                 std::vector<std::string>* warnings) {
  const CalibrationPattern& pattern = s.studio.pattern;
  const std::vector<Eigen::Vector3d> points = pattern.ObjectPoints();
  Rigid3d best;
  int best_seen = -1;
  for (int draw = 0; draw < kMaxViewDraws; ++draw) {
    const Eigen::Vector3d centre = UniformInBox(rng, g.centre_min_m, g.centre_max_m);
    const Eigen::Vector3d to_target = (target.T_world_cam->translation - centre).normalized();
    Eigen::Vector3d normal = (to_target + UniformIn(rng, 0.0, 1.0) * Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d tilt_axis =
        Eigen::AngleAxisd(UniformIn(rng, 0.0, 2.0 * std::numbers::pi), normal) * normal.unitOrthogonal();
    normal = Eigen::AngleAxisd(UniformIn(rng, 0.0, g.max_tilt_rad), tilt_axis) * normal;
    const Eigen::Vector3d x =
        Eigen::AngleAxisd(UniformIn(rng, 0.0, 2.0 * std::numbers::pi), normal) * normal.unitOrthogonal();
    // The printed face (−z of the pattern frame, CalibrationPattern::PrintedFaceNormal) turns to the camera.
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(2) = -normal;
    R.col(1) = R.col(2).cross(x);
    const Eigen::Quaterniond q(R);
    const Rigid3d candidate(q, centre - q * centre_pattern);
    bool above_floor = true;
    for (const Eigen::Vector3d& p : points) above_floor = above_floor && (candidate * p).z() >= kMinBoardHeightM;
    if (!above_floor) continue;
    const std::vector<std::string> seen = SeenBy(cameras, pattern, candidate, s.calibration.max_view_angle_rad);
    const bool target_sees = std::find(seen.begin(), seen.end(), target.id) != seen.end();
    if (target_sees && static_cast<int>(seen.size()) >= g.min_cameras) return candidate;
    if (static_cast<int>(seen.size()) > best_seen) {
      best_seen = static_cast<int>(seen.size());
      best = candidate;
    }
  }
  warnings->push_back("generated calibration view " + std::to_string(view_index) + " (facing " + target.id +
                      "): no draw was seen by " + std::to_string(g.min_cameras) + " cameras including " + target.id +
                      "; kept one seen by " + CountText(std::max(best_seen, 0), "camera", "cameras") +
                      " (check calibration.generate's box against the cameras)");
  return best;
}

// Pattern-frame centre of the printed marks' bounding box.
Eigen::Vector3d PatternCentre(const CalibrationPattern& pattern) {
  const std::vector<Eigen::Vector3d> points = pattern.ObjectPoints();
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return 0.5 * (lo + hi);
}

std::vector<Rigid3d> MakeViews(const Scenario& s, const std::vector<session::TruthCamera>& cameras,
                               std::vector<std::string>* warnings) {
  std::vector<Rigid3d> views = s.calibration.views;
  if (s.calibration.generate && s.calibration.generate->count > 0) {
    const ViewGenerator& g = *s.calibration.generate;
    const std::vector<const session::TruthCamera*> pattern_cameras = PatternCameras(cameras);
    const Eigen::Vector3d centre_pattern = PatternCentre(s.studio.pattern);
    Rng rng = StreamRng(g.seed, "generate/views");
    for (int k = 0; k < g.count; ++k) {
      const session::TruthCamera& target = *pattern_cameras[static_cast<std::size_t>(k) % pattern_cameras.size()];
      const int index =
          static_cast<int>(views.size()) + (static_cast<int>(views.size()) >= s.calibration.floor_view_index);
      views.push_back(DrawView(s, g, pattern_cameras, target, centre_pattern, rng, index, warnings));
    }
  }
  views.insert(views.begin() + s.calibration.floor_view_index, CalibrationPattern::FloorViewPose());
  return views;
}

std::vector<Rigid3d> MakeProbePoses(const Scenario& s) {
  std::vector<Rigid3d> poses;
  if (!s.probing) return poses;
  if (s.probing->path && s.probing->path->count > 0) {
    const ProbePathGenerator& p = *s.probing->path;
    Rng rng = StreamRng(p.seed, "generate/probes");
    const Eigen::Vector2d extent = p.area_max_m - p.area_min_m;
    const double aspect = extent.y() > 0.0 ? extent.x() / extent.y() : 1.0;
    const int nx = std::max(1, static_cast<int>(std::lround(std::sqrt(p.count * std::max(aspect, 1e-3)))));
    const int ny = (p.count + nx - 1) / nx;
    for (int i = 0; i < p.count; ++i) {
      Eigen::Vector2d xy;
      if (p.layout == ProbeLayout::kGrid) {
        const Eigen::Vector2d cell(extent.x() / nx, extent.y() / ny);
        const Eigen::Vector2d jitter(UniformIn(rng, -0.25, 0.25), UniformIn(rng, -0.25, 0.25));
        xy = p.area_min_m +
             Eigen::Vector2d((i % nx + 0.5 + jitter.x()) * cell.x(), (i / nx + 0.5 + jitter.y()) * cell.y());
      } else {
        xy = Eigen::Vector2d(UniformIn(rng, p.area_min_m.x(), p.area_max_m.x()),
                             UniformIn(rng, p.area_min_m.y(), p.area_max_m.y()));
      }
      const double height = UniformIn(rng, p.height_min_m, p.height_max_m);
      const double heading = UniformIn(rng, 0.0, 2.0 * std::numbers::pi);
      const double tilt_azimuth = UniformIn(rng, 0.0, 2.0 * std::numbers::pi);
      const double tilt = UniformIn(rng, 0.0, p.max_tilt_rad);
      const Eigen::Vector3d tilt_axis(std::cos(tilt_azimuth), std::sin(tilt_azimuth), 0.0);
      // Camera z = world z (fisheye pointing up) turned by the heading, then tilted about a horizontal axis.
      const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(tilt, tilt_axis)) *
                                   Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
      poses.emplace_back(q, Eigen::Vector3d(xy.x(), xy.y(), height));
    }
  }
  poses.insert(poses.end(), s.probing->poses.begin(), s.probing->poses.end());
  return poses;
}

void AddCoverageWarnings(const Scenario& s, const session::Truth& truth, std::vector<std::string>* warnings) {
  for (const session::TruthCamera& cam : truth.cameras) {
    if (cam.role == CameraRole::kProbe) continue;
    std::size_t seen = 0;
    bool floor = false;
    for (const session::TruthView& v : truth.views) {
      const bool sees = std::find(v.seen_by.begin(), v.seen_by.end(), cam.id) != v.seen_by.end();
      seen += sees ? 1 : 0;
      floor = floor || (sees && v.floor);
    }
    if (seen == 0) {
      warnings->push_back("camera " + cam.id + " sees no calibration view: it cannot be calibrated");
      continue;
    }
    if (static_cast<int>(seen) < s.calibration.min_views_per_camera) {
      warnings->push_back("camera " + cam.id + " sees " + CountText(seen, "calibration view", "calibration views") +
                          " (fewer than calibration.min_views_per_camera = " +
                          std::to_string(s.calibration.min_views_per_camera) + ")");
    }
    if (!floor) warnings->push_back("camera " + cam.id + " does not see the floor view (the world reference)");
  }
  const int min_witnesses = s.probing ? s.probing->min_witnesses : 0;
  for (const session::TruthProbe& p : truth.probes) {
    if (static_cast<int>(p.rig_seen_by.size()) < min_witnesses) {
      warnings->push_back("probe " + std::to_string(p.index) + ": the rig is seen by " +
                          CountText(p.rig_seen_by.size(), "witness camera", "witness cameras") +
                          (p.rig_seen_by.empty() ? "" : " (" + Join(p.rig_seen_by) + ")") +
                          ", fewer than probing.min_witnesses = " + std::to_string(min_witnesses));
    }
  }
  for (const session::TruthLamp& lamp : truth.lamps) {
    std::size_t seen = 0;
    for (const session::TruthProbe& p : truth.probes) {
      seen += std::find(p.lamps_seen.begin(), p.lamps_seen.end(), lamp.id) != p.lamps_seen.end() ? 1 : 0;
    }
    if (seen < 2) {
      warnings->push_back("lamp " + lamp.id + " is seen by " + CountText(seen, "probe", "probes") +
                          ": it cannot be triangulated (needs ≥ 2)");
    }
  }
}

// Witness cameras that see the whole pattern at T_world_pattern.
std::vector<std::string> WitnessesSeeing(const Scenario& s, const std::vector<session::TruthCamera>& cameras,
                                         const Rigid3d& T_world_pattern) {
  std::vector<std::string> ids;
  for (const session::TruthCamera& c : cameras) {
    if (c.role == CameraRole::kWitness && ObservePattern(c.intrinsics, *c.T_world_cam, s.studio.pattern,
                                                         T_world_pattern, s.calibration.max_view_angle_rad)) {
      ids.push_back(c.id);
    }
  }
  return ids;
}

// The hand-eye pattern standing upright (pattern y = world down, printed face horizontal towards `facing`),
// its centre at `centre_world`.
Rigid3d UprightPatternPose(const CalibrationPattern& pattern, const Eigen::Vector3d& centre_world,
                           const Eigen::Vector3d& facing) {
  Eigen::Matrix3d R;
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = -facing;  // the printed face is the pattern's −z side
  R.col(0) = R.col(1).cross(R.col(2));
  const Eigen::Quaterniond q(R);
  return Rigid3d(q, centre_world - q * PatternCentre(pattern));
}

// Default hand-eye pattern pose: upright at the set's centre (the witness ring's look-at point in x, y), its centre
// 1.2 m high, facing the azimuth (of 72) from which the most witnesses see it whole (ties: the smallest azimuth).
constexpr double kHandEyePatternHeightM = 1.2;
constexpr int kHandEyeAzimuths = 72;

Rigid3d DefaultHandEyePattern(const Scenario& s, const std::vector<session::TruthCamera>& cameras) {
  const Eigen::Vector3d centre(s.witness_ring ? s.witness_ring->look_at_m.x() : 0.0,
                               s.witness_ring ? s.witness_ring->look_at_m.y() : 0.0, kHandEyePatternHeightM);
  Rigid3d best;
  int best_seen = -1;
  for (int k = 0; k < kHandEyeAzimuths; ++k) {
    const double azimuth = 2.0 * std::numbers::pi * k / kHandEyeAzimuths;
    const Rigid3d pose =
        UprightPatternPose(s.studio.pattern, centre, Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0));
    const int seen = static_cast<int>(WitnessesSeeing(s, cameras, pose).size());
    if (seen > best_seen) {
      best_seen = seen;
      best = pose;
    }
  }
  return best;
}

// Witness cameras that see ≥ kMinMarkersForRig markers of the rig at T_world_rig.
std::vector<std::string> RigSeenBy(const Scenario& s, const std::vector<session::TruthCamera>& cameras,
                                   const Rigid3d& T_world_rig) {
  std::vector<std::string> ids;
  for (const session::TruthCamera& cam : cameras) {
    if (cam.role != CameraRole::kWitness) continue;
    int markers = 0;
    for (const RigMarker& m : s.studio.rig->markers) {
      markers += ObserveMarker(cam.intrinsics, *cam.T_world_cam, T_world_rig * m.position_rig_m, m.diameter_m) ? 1 : 0;
    }
    if (markers >= kMinMarkersForRig) ids.push_back(cam.id);
  }
  return ids;
}

// Whether the probe camera at T_world_probe sees the whole pattern inside its image circle.
bool ProbeSeesPattern(const Scenario& s, const session::TruthCamera& probe, const Rigid3d& T_world_probe,
                      const Rigid3d& T_world_pattern) {
  if (!ObservePattern(probe.intrinsics, T_world_probe, s.studio.pattern, T_world_pattern,
                      s.calibration.max_view_angle_rad)) {
    return false;
  }
  const Rigid3d T_probe_pattern = T_world_probe.Inverse() * T_world_pattern;
  for (const Eigen::Vector3d& p : s.studio.pattern.ObjectPoints()) {
    const Eigen::Vector3d p_cam = T_probe_pattern * p;
    if (std::atan2(p_cam.head<2>().norm(), p_cam.z()) > s.probe_max_field_angle_rad) return false;
  }
  return true;
}

// Draws per generated hand-eye station before settling for the best candidate.
constexpr int kMaxStationDraws = 200;
// A station's probe camera must stay this far above the floor (metres).
constexpr double kMinStationHeightM = 0.3;

// Generated then explicit T_world_probe of the hand-eye stations (docs/formats.md "Hand-eye").
std::vector<Rigid3d> MakeStations(const Scenario& s, const std::vector<session::TruthCamera>& cameras,
                                  const session::TruthCamera& probe, const Rigid3d& T_world_pattern,
                                  std::vector<std::string>* warnings) {
  const HandEyePlan& plan = *s.hand_eye;
  std::vector<Rigid3d> poses;
  if (plan.stations && plan.stations->count > 0) {
    const HandEyeStationGenerator& g = *plan.stations;
    const int min_witnesses = s.probing ? s.probing->min_witnesses : 2;
    const Eigen::Vector3d centre = T_world_pattern * PatternCentre(s.studio.pattern);
    const Eigen::Vector3d normal = T_world_pattern.rotation * CalibrationPattern::PrintedFaceNormal();
    const Rigid3d T_cam_rig = ToRigid3d(*s.studio.rig->T_rig_cam).Inverse();
    Rng rng = StreamRng(g.seed, "generate/hand_eye");
    for (int k = 0; k < g.count; ++k) {
      Rigid3d best;
      int best_score = -1;
      for (int draw = 0; draw < kMaxStationDraws; ++draw) {
        const double distance = UniformIn(rng, g.distance_min_m, g.distance_max_m);
        const Eigen::Vector3d off_axis =
            Eigen::AngleAxisd(UniformIn(rng, 0.0, 2.0 * std::numbers::pi), normal) * normal.unitOrthogonal();
        const Eigen::Vector3d direction = Eigen::AngleAxisd(UniformIn(rng, 0.0, g.max_off_axis_rad), off_axis) * normal;
        const Eigen::Vector3d position = centre + distance * direction;
        const Eigen::Vector3d to_pattern = (centre - position).normalized();
        const Eigen::Vector3d tilt_axis =
            Eigen::AngleAxisd(UniformIn(rng, 0.0, 2.0 * std::numbers::pi), to_pattern) * to_pattern.unitOrthogonal();
        const Eigen::Vector3d axis = Eigen::AngleAxisd(UniformIn(rng, 0.0, g.max_tilt_rad), tilt_axis) * to_pattern;
        const double roll = UniformIn(rng, 0.0, 2.0 * std::numbers::pi);
        if (position.z() < kMinStationHeightM || axis.head<2>().norm() < 1e-3) continue;
        const Rigid3d T_world_probe = LookAtPose(position, position + axis, roll);
        const bool sees = ProbeSeesPattern(s, probe, T_world_probe, T_world_pattern);
        const int witnesses = static_cast<int>(RigSeenBy(s, cameras, T_world_probe * T_cam_rig).size());
        if (sees && witnesses >= min_witnesses) {
          best = T_world_probe;
          best_score = std::numeric_limits<int>::max();
          break;
        }
        const int score = (sees ? 1000 : 0) + witnesses;
        if (score > best_score) {
          best_score = score;
          best = T_world_probe;
        }
      }
      if (best_score != std::numeric_limits<int>::max()) {
        warnings->push_back("generated hand-eye station " + std::to_string(k) + ": no draw had the whole pattern in " +
                            "the probe's view and the rig seen by " + std::to_string(min_witnesses) +
                            " witness cameras; kept the best (check hand_eye.stations against the cameras)");
      }
      poses.push_back(best);
    }
  }
  poses.insert(poses.end(), plan.poses.begin(), plan.poses.end());
  return poses;
}

void AddHandEye(const Scenario& s, GeneratedStudio* g) {
  session::Truth& truth = g->truth;
  const session::TruthCamera* probe = nullptr;
  for (const session::TruthCamera& c : truth.cameras) {
    if (c.role == CameraRole::kProbe) probe = &c;
  }
  session::TruthHandEye h;
  h.T_world_pattern = s.hand_eye->pattern_pose ? *s.hand_eye->pattern_pose : DefaultHandEyePattern(s, truth.cameras);
  h.pattern_seen_by = WitnessesSeeing(s, truth.cameras, h.T_world_pattern);
  if (h.pattern_seen_by.empty()) {
    g->warnings.push_back("hand-eye pattern: no witness camera sees it whole (the phase cannot calibrate T_rig_cam)");
  }
  const std::vector<Rigid3d> poses = MakeStations(s, truth.cameras, *probe, h.T_world_pattern, &g->warnings);
  const Timeline& t = g->timeline;
  h.begin_ns = t.hand_eye_begin_ns;
  h.end_ns = t.hand_eye_end_ns;
  const double step_s = s.hand_eye->window_s + s.hand_eye->transit_s;
  const Rigid3d T_cam_rig = truth.T_rig_cam.Inverse();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    session::TruthProbe station;
    station.index = static_cast<int>(i);
    station.window_begin_ns = t.hand_eye_begin_ns + Seconds(static_cast<double>(i) * step_s);
    station.window_end_ns = station.window_begin_ns + Seconds(s.hand_eye->window_s);
    station.capture_timestamp_ns = station.window_begin_ns + Seconds(0.5 * s.hand_eye->window_s);
    station.T_world_probe = poses[i];
    station.T_world_rig = poses[i] * T_cam_rig;
    station.rig_seen_by = RigSeenBy(s, truth.cameras, station.T_world_rig);
    h.probe_sees_pattern.push_back(ProbeSeesPattern(s, *probe, station.T_world_probe, h.T_world_pattern));
    h.stations.push_back(std::move(station));
  }
  truth.hand_eye = std::move(h);
}

}  // namespace

Rigid3d LookAtPose(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at, double roll_rad) {
  const Eigen::Vector3d forward = (look_at - position).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d R;
  R.col(0) = right;
  R.col(1) = forward.cross(right);  // image down
  R.col(2) = forward;
  return Rigid3d(Eigen::Quaterniond(R) * Eigen::Quaterniond(Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ())),
                 position);
}

Timeline MakeTimeline(const Scenario& s, int num_views, int num_probes, int num_stations) {
  Timeline t;
  t.start_ns = s.start_time_ns;
  t.frame_period_ns = std::llround(1e9 / s.fps);
  const int64_t frames_per_view = std::max<int64_t>(1, std::llround(s.calibration.view_interval_s * s.fps));
  const int64_t begin_frame = (kNsPerSecond / 2 + t.frame_period_ns - 1) / t.frame_period_ns;
  t.calibration_begin_ns = t.FrameTime(begin_frame);
  for (int k = 0; k < num_views; ++k) t.view_frames.push_back(begin_frame + (k + 1) * frames_per_view);
  t.calibration_end_ns = t.FrameTime(begin_frame + (num_views + 1) * frames_per_view);
  t.probing_begin_ns = t.calibration_end_ns + kNsPerSecond;
  t.probing_end_ns = t.probing_begin_ns;
  if (s.probing && num_probes > 0) {
    const double step_s = s.probing->window_s + s.probing->transit_s;
    t.probing_end_ns = t.probing_begin_ns + Seconds((num_probes - 1) * step_s + s.probing->window_s) + kNsPerSecond / 2;
  }
  t.end_ns = s.probing ? t.probing_end_ns : t.calibration_end_ns;
  if (s.hand_eye) {
    t.hand_eye_begin_ns = t.end_ns + kNsPerSecond;
    const double step_s = s.hand_eye->window_s + s.hand_eye->transit_s;
    t.hand_eye_end_ns = t.hand_eye_begin_ns + kNsPerSecond / 2;
    if (num_stations > 0) t.hand_eye_end_ns += Seconds((num_stations - 1) * step_s + s.hand_eye->window_s);
    t.end_ns = t.hand_eye_end_ns;
  }
  return t;
}

GeneratedStudio GenerateStudio(const Scenario& s) {
  GeneratedStudio g;
  session::Truth& truth = g.truth;
  truth.scenario = std::filesystem::path(s.file_name).filename().string();
  truth.seed = s.seed;
  truth.cameras = MakeCameras(s);
  truth.pattern = s.studio.pattern;
  truth.T_rig_cam = ToRigid3d(*s.studio.rig->T_rig_cam);
  truth.radiometric_alpha = s.studio.radiometric_alpha.value_or(0.0);
  for (const ScenarioLamp& l : s.lamps)
    truth.lamps.push_back({l.id, l.position_m, l.direction, l.k1, l.k2, l.radius_m});

  const std::vector<Rigid3d> views = MakeViews(s, truth.cameras, &g.warnings);
  const std::vector<Rigid3d> probes = MakeProbePoses(s);
  const int stations =
      s.hand_eye ? (s.hand_eye->stations ? s.hand_eye->stations->count : 0) + static_cast<int>(s.hand_eye->poses.size())
                 : 0;
  g.timeline = MakeTimeline(s, static_cast<int>(views.size()), static_cast<int>(probes.size()), stations);

  const std::vector<const session::TruthCamera*> pattern_cameras = PatternCameras(truth.cameras);
  for (std::size_t k = 0; k < views.size(); ++k) {
    session::TruthView v;
    v.index = static_cast<int>(k);
    v.timestamp_ns = g.timeline.FrameTime(g.timeline.view_frames[k]);
    v.floor = static_cast<int>(k) == s.calibration.floor_view_index;
    v.T_world_pattern = views[k];
    v.seen_by = SeenBy(pattern_cameras, truth.pattern, v.T_world_pattern, s.calibration.max_view_angle_rad);
    truth.views.push_back(std::move(v));
  }

  const session::TruthCamera* probe_camera = nullptr;
  for (const session::TruthCamera& c : truth.cameras) {
    if (c.role == CameraRole::kProbe) probe_camera = &c;
  }
  const Rigid3d T_cam_rig = truth.T_rig_cam.Inverse();
  for (std::size_t i = 0; i < probes.size(); ++i) {
    session::TruthProbe p;
    p.index = static_cast<int>(i);
    const double step_s = s.probing->window_s + s.probing->transit_s;
    p.window_begin_ns = g.timeline.probing_begin_ns + Seconds(static_cast<double>(i) * step_s);
    p.window_end_ns = p.window_begin_ns + Seconds(s.probing->window_s);
    p.capture_timestamp_ns = p.window_begin_ns + Seconds(0.5 * s.probing->window_s);
    p.T_world_probe = probes[i];
    p.T_world_rig = p.T_world_probe * T_cam_rig;
    p.rig_seen_by = RigSeenBy(s, truth.cameras, p.T_world_rig);
    for (const session::TruthLamp& lamp : truth.lamps) {
      if (ObserveLamp(probe_camera->intrinsics, p.T_world_probe, lamp, truth.radiometric_alpha,
                      s.probe_max_field_angle_rad)) {
        p.lamps_seen.push_back(lamp.id);
      }
    }
    truth.probes.push_back(std::move(p));
  }
  if (s.hand_eye) AddHandEye(s, &g);
  AddCoverageWarnings(s, truth, &g.warnings);
  return g;
}

Studio HostStudio(const Scenario& s, const session::Truth& truth) {
  Studio studio;
  studio.name = s.studio.name;
  for (const session::TruthCamera& c : truth.cameras) {
    StudioCamera cam;
    cam.id = c.id;
    cam.role = c.role;
    cam.unit_id = c.unit_id;
    cam.intrinsics = c.intrinsics;
    if (c.role != CameraRole::kProbe) cam.intrinsics.params.clear();  // calibration finds them
    if (const StudioCamera* given = s.studio.FindCamera(c.id)) cam.curve_public_key = given->curve_public_key;
    studio.cameras.push_back(std::move(cam));
  }
  studio.pattern = s.studio.pattern;
  Rig rig = *s.studio.rig;
  Rigid3d nominal = truth.T_rig_cam;
  // A fixed direction of the CAD error (not drawn: the same nominal value for every seed), rotation about the
  // probe camera's axis (1, 2, 3)/√14, translation along (2, −1, 2)/3 in the rig frame.
  const RigNominalError& cad = s.rig_nominal_error;
  if (cad.rotation_rad > 0.0 || cad.translation_m > 0.0) {
    nominal =
        Rigid3d(nominal.rotation * AngleAxisToQuaternion(cad.rotation_rad * Eigen::Vector3d(1, 2, 3).normalized()),
                nominal.translation + cad.translation_m * Eigen::Vector3d(2, -1, 2) / 3.0);
  }
  const double sigma_r = s.noise.T_rig_cam_rotation_rad;
  const double sigma_t = s.noise.T_rig_cam_translation_m;
  if (sigma_r > 0.0 || sigma_t > 0.0) {
    Rng rng = StreamRng(s.seed, "noise/T_rig_cam");
    Eigen::Vector3d omega, upsilon;
    for (int i = 0; i < 3; ++i) omega[i] = sigma_r * rng.Normal();
    for (int i = 0; i < 3; ++i) upsilon[i] = sigma_t * rng.Normal();
    nominal = Rigid3d(nominal.rotation * AngleAxisToQuaternion(omega), nominal.translation + upsilon);
  }
  rig.T_rig_cam = ToStudioPose(nominal);
  rig.T_rig_cam_sigma.reset();
  if (sigma_r > 0.0 && sigma_t > 0.0) rig.T_rig_cam_sigma = PoseSigma{sigma_r, sigma_t};
  studio.rig = rig;
  if (s.radiometric_alpha_known) studio.radiometric_alpha = truth.radiometric_alpha;
  return studio;
}

}  // namespace lightcap::sim
