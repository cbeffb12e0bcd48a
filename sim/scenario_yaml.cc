// Reading scenario files (lightcap.scenario/1): strict, with one-line "file:line: field: problem" errors.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/studio/studio_yaml_nodes.h"
#include "common/session/session_folder.h"
#include "common/session/yaml_fields.h"
#include "common/studio/studio_yaml.h"
#include "sim/scenario.h"

namespace lightcap::sim {
namespace {

using session::ReadInt64;
using session::ReadIntrinsics;
using session::ReadUint64;
using session::ReadVector2;
using session::ReadVector3;

constexpr double kDegToRad = std::numbers::pi / 180.0;

double NonNegative(const YamlNode& node) {
  const double v = node.AsDouble();
  if (!(v >= 0.0)) node.Fail("must be ≥ 0, got " + node.AsString());
  return v;
}

double AngleDegInOpenRange(const YamlNode& node, double lo_deg, double hi_deg, const std::string& what) {
  const double v = node.AsDouble();
  if (!(v > lo_deg && v < hi_deg)) {
    node.Fail("must be in (" + session::YamlNumber(lo_deg) + ", " + session::YamlNumber(hi_deg) + ") deg" + what +
              ", got " + node.AsString());
  }
  return v * kDegToRad;
}

// Same characters as a camera id (docs/formats.md "Camera").
void CheckId(const YamlNode& node, const std::string& id) {
  if (id.empty() || id.size() > 64) node.Fail("must be 1 to 64 characters, got " + std::to_string(id.size()));
  for (const char c : id) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
    if (!ok) node.Fail("'" + id + "' has a character other than letters, digits, '_', '-', '.'");
  }
}

// The `studio` map is a studio.yaml: parse its own text with ParseStudio, so every rule and message of the
// studio format applies, and map the lines and field paths back into the scenario file. The text is the lines of
// the map (the scenario's top-level keys are at column 0, so the map ends at the next line starting at column 0
// that is not a comment); characters before the map's first column on its first line become spaces, so every
// line keeps its column and its line number minus `first_line`.
Studio ParseInlineStudio(const std::string& text, const YamlNode& node) {
  if (!node.IsMap()) node.Fail("expected the studio description: a map starting with format: lightcap.studio/1");
  const int first_line = node.raw().Mark().line;  // 0-based line of the map's first character
  const int first_column = node.raw().Mark().column;
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string extracted;
  for (int i = first_line; i < static_cast<int>(lines.size()); ++i) {
    std::string line = lines[static_cast<std::size_t>(i)];
    if (i == first_line) {
      line = std::string(static_cast<std::size_t>(first_column), ' ') +
             line.substr(static_cast<std::size_t>(first_column));
    } else if (!line.empty() && line[0] != ' ' && line[0] != '#' && line[0] != '\r') {
      break;
    }
    extracted += line + "\n";
  }
  try {
    return ParseStudio(extracted, node.file());
  } catch (const InputError& e) {
    const std::string prefix = FormatInputMessage(e.where(), "");
    const std::string message = e.what();
    const std::string problem =
        message.compare(0, prefix.size(), prefix) == 0 ? message.substr(prefix.size()) : message;
    InputLocation where = e.where();
    where.file = node.file();
    where.line = where.line > 0 ? where.line + first_line : node.line();
    where.field = where.field.empty() ? "studio" : "studio." + where.field;
    throw InputError(where, problem);
  }
}

WitnessRing ParseWitnessRing(const YamlNode& node) {
  node.CheckKeys({"count", "set_size_m", "centre_m", "margin_m", "height_m", "look_at_m", "start_azimuth_deg",
                  "intrinsics", "id_prefix", "unit_id_prefix"});
  WitnessRing ring;
  ring.count = node.Required("count").AsIntInRange(1, 256);
  const YamlNode size = node.Required("set_size_m");
  ring.set_size_m = ReadVector2(size);
  if (!(ring.set_size_m.minCoeff() > 0.0)) size.Fail("both extents must be > 0 m");
  if (const std::optional<YamlNode> c = node.Optional("centre_m")) ring.centre_m = ReadVector2(*c);
  if (const std::optional<YamlNode> m = node.Optional("margin_m")) ring.margin_m = NonNegative(*m);
  ring.height_m = node.Required("height_m").AsPositiveDouble();
  ring.look_at_m = Eigen::Vector3d(ring.centre_m.x(), ring.centre_m.y(), 1.0);
  if (const std::optional<YamlNode> l = node.Optional("look_at_m")) ring.look_at_m = ReadVector3(*l);
  ring.start_azimuth_rad = node.OptionalDouble("start_azimuth_deg", 0.0) * kDegToRad;
  ring.intrinsics = ReadIntrinsics(node.Required("intrinsics"), /*params_required=*/true);
  ring.id_prefix = node.OptionalString("id_prefix", ring.id_prefix);
  ring.unit_id_prefix = node.OptionalString("unit_id_prefix", ring.unit_id_prefix);
  if (const std::optional<YamlNode> p = node.Optional("id_prefix")) CheckId(*p, ring.CameraId(ring.count - 1));
  if (const std::optional<YamlNode> p = node.Optional("unit_id_prefix")) {
    CheckId(*p, ring.unit_id_prefix + ring.CameraId(ring.count - 1));
  }
  return ring;
}

CameraPlacement ParsePlacement(const YamlNode& node) {
  node.CheckKeys({"camera", "position_m", "look_at_m", "roll_deg"});
  CameraPlacement p;
  p.camera_id = node.Required("camera").AsNonEmptyString();
  p.position_m = ReadVector3(node.Required("position_m"));
  const YamlNode look = node.Required("look_at_m");
  p.look_at_m = ReadVector3(look);
  const Eigen::Vector3d axis = p.look_at_m - p.position_m;
  if (!(axis.head<2>().norm() > 1e-6 * axis.norm())) {
    look.Fail("must not be straight above or below position_m (the image x axis would be undefined)");
  }
  p.roll_rad = node.OptionalDouble("roll_deg", 0.0) * kDegToRad;
  return p;
}

ViewGenerator ParseViewGenerator(const YamlNode& node) {
  node.CheckKeys({"count", "centre_min_m", "centre_max_m", "max_tilt_deg", "min_cameras", "seed"});
  ViewGenerator g;
  g.count = node.Required("count").AsIntInRange(0, 10000);
  g.centre_min_m = ReadVector3(node.Required("centre_min_m"));
  const YamlNode max = node.Required("centre_max_m");
  g.centre_max_m = ReadVector3(max);
  if (!(g.centre_max_m.array() >= g.centre_min_m.array()).all()) max.Fail("must be ≥ centre_min_m on every axis");
  if (const std::optional<YamlNode> t = node.Optional("max_tilt_deg"))
    g.max_tilt_rad = t->AsDoubleInRange(0, 90) * kDegToRad;
  if (const std::optional<YamlNode> m = node.Optional("min_cameras")) g.min_cameras = m->AsIntInRange(1, 10000);
  if (const std::optional<YamlNode> seed = node.Optional("seed")) g.seed = ReadUint64(*seed);
  return g;
}

CalibrationPlan ParseCalibration(const YamlNode& node) {
  node.CheckKeys(
      {"view_interval_s", "floor_view_index", "views", "generate", "max_view_angle_deg", "min_views_per_camera"});
  CalibrationPlan plan;
  if (const std::optional<YamlNode> v = node.Optional("view_interval_s")) plan.view_interval_s = v->AsPositiveDouble();
  if (const std::optional<YamlNode> views = node.Optional("views")) {
    for (const YamlNode& v : views->Elements()) plan.views.push_back(ParsePoseNode(v));
  }
  if (const std::optional<YamlNode> g = node.Optional("generate")) plan.generate = ParseViewGenerator(*g);
  if (const std::optional<YamlNode> f = node.Optional("floor_view_index")) {
    const int others = static_cast<int>(plan.views.size()) + (plan.generate ? plan.generate->count : 0);
    plan.floor_view_index = f->AsIntInRange(0, others);
  }
  if (const std::optional<YamlNode> a = node.Optional("max_view_angle_deg")) {
    plan.max_view_angle_rad = AngleDegInOpenRange(*a, 0, 90, "");
  }
  if (const std::optional<YamlNode> m = node.Optional("min_views_per_camera")) {
    plan.min_views_per_camera = m->AsIntInRange(0, 1000000);
  }
  return plan;
}

ProbePathGenerator ParseProbePath(const YamlNode& node) {
  node.CheckKeys({"count", "layout", "area_min_m", "area_max_m", "height_m", "max_tilt_deg", "seed"});
  ProbePathGenerator p;
  p.count = node.Required("count").AsIntInRange(0, 100000);
  if (const std::optional<YamlNode> l = node.Optional("layout")) {
    p.layout = l->AsChoice({"grid", "random"}) == 0 ? ProbeLayout::kGrid : ProbeLayout::kRandom;
  }
  p.area_min_m = ReadVector2(node.Required("area_min_m"));
  const YamlNode max = node.Required("area_max_m");
  p.area_max_m = ReadVector2(max);
  if (!(p.area_max_m.array() >= p.area_min_m.array()).all()) max.Fail("must be ≥ area_min_m in x and y");
  const YamlNode height = node.Required("height_m");
  const Eigen::Vector2d h = ReadVector2(height);
  if (!(h.x() > 0.0 && h.y() >= h.x())) height.Fail("expected [min, max] with 0 < min ≤ max");
  p.height_min_m = h.x();
  p.height_max_m = h.y();
  if (const std::optional<YamlNode> t = node.Optional("max_tilt_deg"))
    p.max_tilt_rad = t->AsDoubleInRange(0, 90) * kDegToRad;
  if (const std::optional<YamlNode> seed = node.Optional("seed")) p.seed = ReadUint64(*seed);
  return p;
}

ProbingPlan ParseProbing(const YamlNode& node) {
  node.CheckKeys({"window_s", "transit_s", "stream_transit", "path", "poses", "min_witnesses"});
  ProbingPlan plan;
  if (const std::optional<YamlNode> w = node.Optional("window_s")) plan.window_s = w->AsPositiveDouble();
  if (const std::optional<YamlNode> t = node.Optional("transit_s")) plan.transit_s = NonNegative(*t);
  if (const std::optional<YamlNode> s = node.Optional("stream_transit")) plan.stream_transit = s->AsBool();
  if (const std::optional<YamlNode> p = node.Optional("path")) plan.path = ParseProbePath(*p);
  if (const std::optional<YamlNode> poses = node.Optional("poses")) {
    for (const YamlNode& p : poses->Elements()) plan.poses.push_back(ParsePoseNode(p));
  }
  if (const std::optional<YamlNode> m = node.Optional("min_witnesses")) plan.min_witnesses = m->AsIntInRange(0, 10000);
  return plan;
}

HandEyeStationGenerator ParseHandEyeStations(const YamlNode& node) {
  node.CheckKeys({"count", "distance_m", "max_off_axis_deg", "max_tilt_deg", "seed"});
  HandEyeStationGenerator g;
  g.count = node.Required("count").AsIntInRange(0, 10000);
  if (const std::optional<YamlNode> d = node.Optional("distance_m")) {
    const Eigen::Vector2d range = ReadVector2(*d);
    if (!(range.x() > 0.0 && range.y() >= range.x())) d->Fail("expected [min, max] with 0 < min ≤ max");
    g.distance_min_m = range.x();
    g.distance_max_m = range.y();
  }
  if (const std::optional<YamlNode> a = node.Optional("max_off_axis_deg"))
    g.max_off_axis_rad = a->AsDoubleInRange(0, 80) * kDegToRad;
  if (const std::optional<YamlNode> t = node.Optional("max_tilt_deg"))
    g.max_tilt_rad = t->AsDoubleInRange(0, 80) * kDegToRad;
  if (const std::optional<YamlNode> seed = node.Optional("seed")) g.seed = ReadUint64(*seed);
  return g;
}

HandEyePlan ParseHandEye(const YamlNode& node) {
  node.CheckKeys({"pattern_pose", "stations", "poses", "window_s", "transit_s"});
  HandEyePlan plan;
  if (const std::optional<YamlNode> p = node.Optional("pattern_pose")) plan.pattern_pose = ParsePoseNode(*p);
  if (const std::optional<YamlNode> g = node.Optional("stations")) plan.stations = ParseHandEyeStations(*g);
  if (const std::optional<YamlNode> poses = node.Optional("poses")) {
    for (const YamlNode& p : poses->Elements()) plan.poses.push_back(ParsePoseNode(p));
  }
  if (const std::optional<YamlNode> w = node.Optional("window_s")) plan.window_s = w->AsPositiveDouble();
  if (const std::optional<YamlNode> t = node.Optional("transit_s")) plan.transit_s = NonNegative(*t);
  if ((plan.stations ? plan.stations->count : 0) + static_cast<int>(plan.poses.size()) == 0) {
    node.Fail("no station: give stations (a generator with count > 0) or poses");
  }
  return plan;
}

RigNominalError ParseRigNominalError(const YamlNode& node) {
  node.CheckKeys({"rotation_deg", "translation_mm"});
  RigNominalError e;
  if (const std::optional<YamlNode> r = node.Optional("rotation_deg"))
    e.rotation_rad = r->AsDoubleInRange(0, 90) * kDegToRad;
  if (const std::optional<YamlNode> t = node.Optional("translation_mm")) e.translation_m = NonNegative(*t) * 1e-3;
  return e;
}

ScenarioLamp ParseLamp(const YamlNode& node) {
  node.CheckKeys(
      {"id", "position_m", "direction", "aim_at_m", "k1", "k2", "peak_intensity", "beam_angle_deg", "radius_m"});
  ScenarioLamp lamp;
  const YamlNode id = node.Required("id");
  lamp.id = id.AsString();
  CheckId(id, lamp.id);
  lamp.position_m = ReadVector3(node.Required("position_m"));
  const std::optional<YamlNode> direction = node.Optional("direction");
  const std::optional<YamlNode> aim = node.Optional("aim_at_m");
  if (direction.has_value() == aim.has_value()) {
    node.Fail(direction ? "give direction or aim_at_m, not both" : "missing the beam axis: give direction or aim_at_m");
  }
  if (direction) {
    lamp.direction = ReadVector3(*direction);
    if (!(lamp.direction.norm() > 0.0)) direction->Fail("must not be zero");
  } else {
    lamp.direction = ReadVector3(*aim) - lamp.position_m;
    if (!(lamp.direction.norm() > 0.0)) aim->Fail("must differ from position_m");
  }
  lamp.direction.normalize();
  const bool has_k = node.Has("k1") || node.Has("k2");
  const bool has_beam = node.Has("peak_intensity") || node.Has("beam_angle_deg");
  if (has_k == has_beam) {
    node.Fail(has_k ? "give the fall-off as k1 + k2 or as peak_intensity + beam_angle_deg, not both"
                    : "missing the fall-off: give k1 + k2, or peak_intensity + beam_angle_deg");
  }
  if (has_k) {
    const YamlNode k1 = node.Required("k1");
    lamp.k1 = k1.AsDouble();
    if (!(lamp.k1 < 0.0)) k1.Fail("must be < 0 (the intensity falls off the axis), got " + k1.AsString());
    lamp.k2 = node.Required("k2").AsPositiveDouble();
  } else {
    lamp.k2 = node.Required("peak_intensity").AsPositiveDouble();
    const double beam =
        AngleDegInOpenRange(node.Required("beam_angle_deg"), 0, 180, " (full angle at 50 % of the peak)");
    lamp.k1 = -lamp.k2 / (2.0 * (0.5 * beam) * (0.5 * beam));
  }
  if (const std::optional<YamlNode> r = node.Optional("radius_m")) lamp.radius_m = r->AsPositiveDouble();
  return lamp;
}

SensorNoise ParseSensorNoise(const YamlNode& node) {
  node.CheckKeys({"read_sigma", "shot_gain"});
  SensorNoise n;
  if (const std::optional<YamlNode> r = node.Optional("read_sigma")) n.read_sigma = NonNegative(*r);
  if (const std::optional<YamlNode> s = node.Optional("shot_gain")) n.shot_gain = NonNegative(*s);
  return n;
}

NoiseSpec ParseNoise(const YamlNode& node) {
  node.CheckKeys({"pattern_px", "marker_px", "blob_centroid_px", "blob_brightness_rel", "clock_offset_ns",
                  "pattern_dropout", "marker_dropout", "blob_dropout", "message_loss", "T_rig_cam_rotation_deg",
                  "T_rig_cam_translation_m", "sensor"});
  NoiseSpec n;
  const auto non_negative = [&](const char* key, double* out) {
    if (const std::optional<YamlNode> v = node.Optional(key)) *out = NonNegative(*v);
  };
  const auto probability = [&](const char* key, double* out) {
    if (const std::optional<YamlNode> v = node.Optional(key)) *out = v->AsDoubleInRange(0.0, 1.0);
  };
  non_negative("pattern_px", &n.pattern_px);
  non_negative("marker_px", &n.marker_px);
  non_negative("blob_centroid_px", &n.blob_centroid_px);
  non_negative("blob_brightness_rel", &n.blob_brightness_rel);
  non_negative("clock_offset_ns", &n.clock_offset_ns);
  probability("pattern_dropout", &n.pattern_dropout);
  probability("marker_dropout", &n.marker_dropout);
  probability("blob_dropout", &n.blob_dropout);
  probability("message_loss", &n.message_loss);
  non_negative("T_rig_cam_rotation_deg", &n.T_rig_cam_rotation_rad);
  n.T_rig_cam_rotation_rad *= kDegToRad;
  non_negative("T_rig_cam_translation_m", &n.T_rig_cam_translation_m);
  if (const std::optional<YamlNode> sensor = node.Optional("sensor")) {
    sensor->CheckKeys({"witness", "probe", "bracket"});
    if (const std::optional<YamlNode> s = sensor->Optional("witness")) n.sensor.witness = ParseSensorNoise(*s);
    if (const std::optional<YamlNode> s = sensor->Optional("probe")) n.sensor.probe = ParseSensorNoise(*s);
    if (const std::optional<YamlNode> s = sensor->Optional("bracket")) n.sensor.bracket = ParseSensorNoise(*s);
  }
  return n;
}

ProbeExposure ParseProbeExposure(const YamlNode& node) {
  node.CheckKeys({"exposure_times_s", "saturation_value", "response", "hdr_format"});
  ProbeExposure e;
  if (const std::optional<YamlNode> times = node.Optional("exposure_times_s")) {
    for (const YamlNode& t : times->Elements()) e.exposure_times_s.push_back(t.AsPositiveDouble());
  }
  if (const std::optional<YamlNode> s = node.Optional("saturation_value")) e.saturation_value = s->AsPositiveDouble();
  if (const std::optional<YamlNode> r = node.Optional("response")) {
    r->CheckKeys({"curve", "gamma", "gain", "bits"});
    if (const std::optional<YamlNode> c = r->Optional("curve")) {
      const std::size_t curve = c->AsChoice({"linear", "gamma", "srgb"});
      e.response.curve = curve == 0   ? ResponseCurve::kLinear
                         : curve == 1 ? ResponseCurve::kGamma
                                      : ResponseCurve::kSrgb;
    }
    if (const std::optional<YamlNode> g = r->Optional("gamma")) e.response.gamma = g->AsPositiveDouble();
    if (const std::optional<YamlNode> g = r->Optional("gain")) e.response.gain = g->AsPositiveDouble();
    if (const std::optional<YamlNode> b = r->Optional("bits")) e.response.bits = b->AsIntInRange(8, 16);
    if (std::string why; !e.response.Check(&why)) r->Fail(why);
  }
  if (const std::optional<YamlNode> f = node.Optional("hdr_format")) {
    e.hdr_format = f->AsChoice({"hdr", "exr"}) == 0 ? HdrFormat::kRadiance : HdrFormat::kOpenExr;
  }
  return e;
}

Eigen::Vector3d ReadRgb(const YamlNode& node) {
  const Eigen::Vector3d v = ReadVector3(node);
  if (!(v.minCoeff() >= 0.0)) node.Fail("each component must be ≥ 0");
  return v;
}

ProbeEnvironment ParseProbeEnvironment(const YamlNode& node) {
  node.CheckKeys({"zenith_rgb", "horizon_rgb", "floor_rgb", "wall_variation"});
  ProbeEnvironment env;
  if (const std::optional<YamlNode> v = node.Optional("zenith_rgb")) env.zenith_rgb = ReadRgb(*v);
  if (const std::optional<YamlNode> v = node.Optional("horizon_rgb")) env.horizon_rgb = ReadRgb(*v);
  if (const std::optional<YamlNode> v = node.Optional("floor_rgb")) env.floor_rgb = ReadRgb(*v);
  if (const std::optional<YamlNode> v = node.Optional("wall_variation")) {
    env.wall_variation = v->AsDouble();
    if (!(env.wall_variation >= 0.0 && env.wall_variation < 1.0)) v->Fail("must be in [0, 1), got " + v->AsString());
  }
  return env;
}

std::string Stem(const std::string& file_name) { return std::filesystem::path(file_name).stem().string(); }

// The rules that tie the sections together (after each section passed its own checks).
void CheckScenario(const YamlDocument& doc, const Scenario& s) {
  const Studio& studio = s.studio;
  std::set<std::string> ids;
  std::set<std::string> unit_ids;
  int witnesses = 0;
  for (std::size_t i = 0; i < studio.cameras.size(); ++i) {
    const StudioCamera& cam = studio.cameras[i];
    const std::string base = "studio.cameras[" + std::to_string(i) + "]";
    ids.insert(cam.id);
    if (!cam.HasIntrinsicParams()) {
      doc.FailAt(base + ".intrinsics", "a simulated camera needs its true intrinsic params");
    }
    if (cam.role == CameraRole::kProbe) {
      if (!std::holds_alternative<KannalaBrandt>(cam.intrinsics.model)) {
        doc.FailAt(base + ".intrinsics.model", "the probe camera must be kannala_brandt (a fisheye)");
      }
      continue;
    }
    bool placed = false;
    for (const CameraPlacement& p : s.placements) placed = placed || p.camera_id == cam.id;
    if (!cam.T_world_cam && !placed) {
      doc.FailAt(base, "camera '" + cam.id + "' needs a pose: give T_world_cam or a placements entry");
    }
    if (cam.T_world_cam && placed) {
      doc.FailAt(base + ".T_world_cam", "camera '" + cam.id + "' has both T_world_cam and a placements entry");
    }
    if (cam.role == CameraRole::kWitness) {
      ++witnesses;
      if (cam.unit_id.empty()) doc.FailAt(base, "a simulated witness camera needs a unit_id");
      if (cam.unit_id == session::kPrincipalPseudoUnitId) {
        doc.FailAt(base + ".unit_id", "'principal' is the pseudo-unit of the principal camera's detections");
      }
      if (!unit_ids.insert(cam.unit_id).second) {
        doc.FailAt(base + ".unit_id",
                   "unit '" + cam.unit_id + "' streams another camera too (the simulator runs one camera per unit)");
      }
    }
  }
  if (studio.CamerasWithRole(CameraRole::kProbe).empty()) {
    doc.FailAt("studio.cameras", "the scenario needs a probe camera (role probe, kannala_brandt)");
  }
  if (!studio.rig) doc.FailAt("studio", "the scenario needs the probe rig (studio.rig with T_rig_cam)");
  if (!studio.rig->T_rig_cam) doc.FailAt("studio.rig", "a simulated rig needs its true T_rig_cam");
  if (s.witness_ring) {
    for (int i = 0; i < s.witness_ring->count; ++i) {
      const std::string id = s.witness_ring->CameraId(i);
      if (!ids.insert(id).second) doc.FailAt("witness_ring.id_prefix", "generated camera id '" + id + "' is taken");
      if (!unit_ids.insert(s.witness_ring->unit_id_prefix + id).second) {
        doc.FailAt("witness_ring.unit_id_prefix",
                   "generated unit id '" + s.witness_ring->unit_id_prefix + id + "' is taken");
      }
    }
    witnesses += s.witness_ring->count;
  }
  if (witnesses == 0) {
    doc.FailAt("studio.cameras", "no witness camera: add witness cameras to studio.cameras or a witness_ring");
  }
  std::set<std::string> placed;
  for (std::size_t i = 0; i < s.placements.size(); ++i) {
    const std::string field = "placements[" + std::to_string(i) + "].camera";
    const StudioCamera* cam = studio.FindCamera(s.placements[i].camera_id);
    if (cam == nullptr) doc.FailAt(field, "no camera '" + s.placements[i].camera_id + "' in studio.cameras");
    if (cam->role == CameraRole::kProbe) doc.FailAt(field, "the probe camera moves: its poses come from probing");
    if (!placed.insert(cam->id).second) doc.FailAt(field, "camera '" + cam->id + "' is placed twice");
  }
  std::set<std::string> lamp_ids;
  for (std::size_t i = 0; i < s.lamps.size(); ++i) {
    if (!lamp_ids.insert(s.lamps[i].id).second) {
      doc.FailAt("lamps[" + std::to_string(i) + "].id", "duplicate lamp id '" + s.lamps[i].id + "'");
    }
  }
}

}  // namespace

double ProbeExposure::SaturationRadiance() const {
  if (saturation_value) return *saturation_value;
  if (!exposure_times_s.empty()) {
    double shortest = exposure_times_s.front();
    for (const double t : exposure_times_s) shortest = std::min(shortest, t);
    return 1.0 / (response.gain * shortest);
  }
  return std::numeric_limits<double>::infinity();
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& file_name) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name);
  const YamlNode root = doc.Root();
  session::CheckFormat(root, kScenarioFormat);
  root.CheckKeys({"format", "name", "seed", "start_time_ns", "fps", "heartbeat_interval_s", "studio", "witness_ring",
                  "placements", "calibration", "probing", "hand_eye", "rig_nominal_error", "lamps", "noise",
                  "probe_exposure", "probe_environment", "radiometric_alpha_known", "probe_field_of_view_deg"});
  Scenario s;
  s.file_name = file_name;
  s.name = root.OptionalString("name", Stem(file_name));
  if (const std::optional<YamlNode> seed = root.Optional("seed")) s.seed = ReadUint64(*seed);
  if (const std::optional<YamlNode> t = root.Optional("start_time_ns")) {
    s.start_time_ns = ReadInt64(*t);
    if (s.start_time_ns <= 0) t->Fail("must be > 0 ns");
  }
  if (const std::optional<YamlNode> fps = root.Optional("fps")) s.fps = fps->AsDoubleInRange(1e-3, 1000.0);
  if (const std::optional<YamlNode> h = root.Optional("heartbeat_interval_s")) s.heartbeat_interval_s = NonNegative(*h);
  s.studio = ParseInlineStudio(yaml_text, root.Required("studio"));
  if (!s.studio.radiometric_alpha) s.studio.radiometric_alpha = 0.0;
  if (const std::optional<YamlNode> ring = root.Optional("witness_ring")) s.witness_ring = ParseWitnessRing(*ring);
  if (const std::optional<YamlNode> placements = root.Optional("placements")) {
    for (const YamlNode& p : placements->Elements()) s.placements.push_back(ParsePlacement(p));
  }
  if (const std::optional<YamlNode> c = root.Optional("calibration")) s.calibration = ParseCalibration(*c);
  if (const std::optional<YamlNode> p = root.Optional("probing")) s.probing = ParseProbing(*p);
  if (const std::optional<YamlNode> h = root.Optional("hand_eye")) s.hand_eye = ParseHandEye(*h);
  if (const std::optional<YamlNode> e = root.Optional("rig_nominal_error")) {
    s.rig_nominal_error = ParseRigNominalError(*e);
  }
  if (const std::optional<YamlNode> lamps = root.Optional("lamps")) {
    for (const YamlNode& l : lamps->Elements()) s.lamps.push_back(ParseLamp(l));
  }
  if (const std::optional<YamlNode> n = root.Optional("noise")) s.noise = ParseNoise(*n);
  if (const std::optional<YamlNode> e = root.Optional("probe_exposure")) s.probe_exposure = ParseProbeExposure(*e);
  if (const std::optional<YamlNode> e = root.Optional("probe_environment"))
    s.probe_environment = ParseProbeEnvironment(*e);
  if (const std::optional<YamlNode> k = root.Optional("radiometric_alpha_known"))
    s.radiometric_alpha_known = k->AsBool();
  if (const std::optional<YamlNode> f = root.Optional("probe_field_of_view_deg")) {
    s.probe_max_field_angle_rad = 0.5 * AngleDegInOpenRange(*f, 0, 360, "");
  }
  CheckScenario(doc, s);
  return s;
}

Scenario LoadScenario(const std::filesystem::path& path) { return ParseScenario(ReadTextFile(path), path.string()); }

}  // namespace lightcap::sim
