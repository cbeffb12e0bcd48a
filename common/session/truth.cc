// Reading and writing truth/truth.yaml; the spot light model of DESIGN §2.5.
#include "common/session/truth.h"

#include <cmath>
#include <numbers>

#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/session/yaml_fields.h"
#include "common/studio/studio_yaml_nodes.h"

namespace lightcap::session {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string Indent(int n) { return std::string(static_cast<std::size_t>(n), ' '); }

TruthCamera ParseCamera(const YamlNode& node) {
  node.CheckKeys({"id", "role", "unit_id", "intrinsics", "T_world_cam", "clock_offset_ns"});
  TruthCamera cam;
  cam.id = node.Required("id").AsNonEmptyString();
  const YamlNode role_node = node.Required("role");
  const std::optional<CameraRole> role = CameraRoleFromName(role_node.AsString());
  if (!role)
    role_node.Fail("unknown camera role '" + role_node.AsString() + "' (allowed: " + KnownCameraRoleNames() + ")");
  cam.role = *role;
  cam.unit_id = node.OptionalString("unit_id", "");
  cam.intrinsics = ReadIntrinsics(node.Required("intrinsics"), /*params_required=*/true);
  if (const std::optional<YamlNode> pose = node.Optional("T_world_cam")) cam.T_world_cam = ParsePoseNode(*pose);
  if (const std::optional<YamlNode> offset = node.Optional("clock_offset_ns")) cam.clock_offset_ns = ReadInt64(*offset);
  return cam;
}

TruthView ParseView(const YamlNode& node, int expected_index) {
  node.CheckKeys({"index", "timestamp_ns", "floor", "T_world_pattern", "seen_by"});
  TruthView view;
  const YamlNode index = node.Required("index");
  view.index = index.AsInt();
  if (view.index != expected_index) index.Fail("expected index " + std::to_string(expected_index));
  view.timestamp_ns = ReadInt64(node.Required("timestamp_ns"));
  view.floor = node.Required("floor").AsBool();
  view.T_world_pattern = ParsePoseNode(node.Required("T_world_pattern"));
  if (const std::optional<YamlNode> seen = node.Optional("seen_by")) view.seen_by = ReadStrings(*seen);
  return view;
}

TruthProbe ParseProbe(const YamlNode& node, int expected_index, bool station = false) {
  if (station) {
    node.CheckKeys({"index", "capture_timestamp_ns", "window_begin_ns", "window_end_ns", "T_world_rig", "T_world_probe",
                    "rig_seen_by", "probe_sees_pattern"});
  } else {
    node.CheckKeys({"index", "capture_timestamp_ns", "window_begin_ns", "window_end_ns", "T_world_rig", "T_world_probe",
                    "rig_seen_by", "lamps_seen", "blob_lamps"});
  }
  TruthProbe probe;
  const YamlNode index = node.Required("index");
  probe.index = index.AsInt();
  if (probe.index != expected_index) index.Fail("expected index " + std::to_string(expected_index));
  probe.capture_timestamp_ns = ReadInt64(node.Required("capture_timestamp_ns"));
  probe.window_begin_ns = ReadInt64(node.Required("window_begin_ns"));
  probe.window_end_ns = ReadInt64(node.Required("window_end_ns"));
  probe.T_world_rig = ParsePoseNode(node.Required("T_world_rig"));
  probe.T_world_probe = ParsePoseNode(node.Required("T_world_probe"));
  if (const std::optional<YamlNode> v = node.Optional("rig_seen_by")) probe.rig_seen_by = ReadStrings(*v);
  if (const std::optional<YamlNode> v = node.Optional("lamps_seen")) probe.lamps_seen = ReadStrings(*v);
  if (const std::optional<YamlNode> v = node.Optional("blob_lamps")) probe.blob_lamps = ReadStrings(*v);
  return probe;
}

TruthHandEye ParseHandEye(const YamlNode& node) {
  node.CheckKeys({"begin_ns", "end_ns", "T_world_pattern", "pattern_seen_by", "stations"});
  TruthHandEye h;
  h.begin_ns = ReadInt64(node.Required("begin_ns"));
  h.end_ns = ReadInt64(node.Required("end_ns"));
  h.T_world_pattern = ParsePoseNode(node.Required("T_world_pattern"));
  if (const std::optional<YamlNode> v = node.Optional("pattern_seen_by")) h.pattern_seen_by = ReadStrings(*v);
  for (const YamlNode& s : node.Required("stations").Elements()) {
    h.stations.push_back(ParseProbe(s, static_cast<int>(h.stations.size()), /*station=*/true));
    h.probe_sees_pattern.push_back(s.Required("probe_sees_pattern").AsBool());
  }
  return h;
}

// The fields a probe capture and a hand-eye station share, as a list entry indented by `indent` spaces.
std::string StationYaml(const TruthProbe& p, int indent) {
  const std::string field = Indent(indent + 2);
  std::string out = Indent(indent) + "- index: " + std::to_string(p.index) + "\n";
  out += field + "capture_timestamp_ns: " + std::to_string(p.capture_timestamp_ns) + "\n";
  out += field + "window_begin_ns: " + std::to_string(p.window_begin_ns) + "\n";
  out += field + "window_end_ns: " + std::to_string(p.window_end_ns) + "\n";
  out += field + "T_world_rig: " + YamlPose(p.T_world_rig) + "\n";
  out += field + "T_world_probe: " + YamlPose(p.T_world_probe) + "\n";
  out += field + "rig_seen_by: " + YamlIdList(p.rig_seen_by) + "\n";
  return out;
}

TruthLamp ParseLamp(const YamlNode& node) {
  node.CheckKeys({"id", "position_m", "direction", "k1", "k2", "cutoff_half_angle_deg", "beam_angle_deg", "radius_m"});
  TruthLamp lamp;
  lamp.id = node.Required("id").AsNonEmptyString();
  lamp.position_m = ReadVector3(node.Required("position_m"));
  const YamlNode direction = node.Required("direction");
  lamp.direction = ReadVector3(direction);
  if (!(lamp.direction.norm() > 0.0)) direction.Fail("must not be zero");
  lamp.direction.normalize();
  const YamlNode k1 = node.Required("k1");
  lamp.k1 = k1.AsDouble();
  if (!(lamp.k1 < 0.0)) k1.Fail("must be < 0");
  lamp.k2 = node.Required("k2").AsPositiveDouble();
  lamp.radius_m = node.Required("radius_m").AsPositiveDouble();
  // cutoff_half_angle_deg and beam_angle_deg are derived from k1, k2 (for readers); present but not read back.
  node.Required("cutoff_half_angle_deg").AsDouble();
  node.Required("beam_angle_deg").AsDouble();
  return lamp;
}

}  // namespace

double TruthLamp::Intensity(double phi_rad) const {
  const double i = k1 * phi_rad * phi_rad + k2;
  return i > 0.0 ? i : 0.0;
}

double TruthLamp::CutoffHalfAngleRad() const { return std::sqrt(-k2 / k1); }

double TruthLamp::BeamAngleRad() const { return 2.0 * std::sqrt(-k2 / (2.0 * k1)); }

double TruthLamp::K1FromBeamAngle(double k2, double beam_angle_rad) {
  const double half = 0.5 * beam_angle_rad;
  return -k2 / (2.0 * half * half);
}

const TruthCamera* Truth::FindCamera(std::string_view id) const {
  for (const TruthCamera& c : cameras) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const TruthLamp* Truth::FindLamp(std::string_view id) const {
  for (const TruthLamp& l : lamps) {
    if (l.id == id) return &l;
  }
  return nullptr;
}

std::string TruthToYaml(const Truth& truth) {
  std::string out =
      "# lightcap ground truth; format: docs/formats.md, \"Ground truth\". World = floor view's pattern frame.\n";
  out += "format: " + std::string(kTruthFormat) + "\n";
  out += "scenario: " + YamlQuoted(truth.scenario) + "\n";
  out += "seed: " + std::to_string(truth.seed) + "\n";
  out += truth.cameras.empty() ? "cameras: []\n" : "cameras:\n";
  for (const TruthCamera& c : truth.cameras) {
    out += "  - id: " + c.id + "\n";
    out += "    role: " + std::string(CameraRoleName(c.role)) + "\n";
    if (!c.unit_id.empty()) out += "    unit_id: " + c.unit_id + "\n";
    out += "    intrinsics: " + YamlIntrinsics(c.intrinsics) + "\n";
    if (c.T_world_cam) out += "    T_world_cam: " + YamlPose(*c.T_world_cam) + "\n";
    out += "    clock_offset_ns: " + std::to_string(c.clock_offset_ns) + "\n";
  }
  out += "pattern: " + YamlPattern(truth.pattern) + "\n";
  out += "T_rig_cam: " + YamlPose(truth.T_rig_cam) + "\n";
  out += "radiometric_alpha: " + YamlNumber(truth.radiometric_alpha) + "\n";
  out += truth.views.empty() ? "calibration_views: []\n" : "calibration_views:\n";
  for (const TruthView& v : truth.views) {
    out += "  - index: " + std::to_string(v.index) + "\n";
    out += "    timestamp_ns: " + std::to_string(v.timestamp_ns) + "\n";
    out += std::string("    floor: ") + (v.floor ? "true" : "false") + "\n";
    out += "    T_world_pattern: " + YamlPose(v.T_world_pattern) + "\n";
    out += "    seen_by: " + YamlIdList(v.seen_by) + "\n";
  }
  out += truth.probes.empty() ? "probes: []\n" : "probes:\n";
  for (const TruthProbe& p : truth.probes) {
    out += StationYaml(p, 2);
    out += "    lamps_seen: " + YamlIdList(p.lamps_seen) + "\n";
    if (!p.blob_lamps.empty()) out += "    blob_lamps: " + YamlIdList(p.blob_lamps) + "\n";
  }
  out += truth.lamps.empty() ? "lamps: []\n" : "lamps:\n";
  for (const TruthLamp& l : truth.lamps) {
    out += "  - id: " + l.id + "\n";
    out += Indent(4) + "position_m: " + YamlVector(l.position_m) + "\n";
    out += Indent(4) + "direction: " + YamlVector(l.direction) + "\n";
    out += Indent(4) + "k1: " + YamlNumber(l.k1) + "\n";
    out += Indent(4) + "k2: " + YamlNumber(l.k2) + "\n";
    out += Indent(4) + "cutoff_half_angle_deg: " + YamlNumber(l.CutoffHalfAngleRad() * kRadToDeg) + "\n";
    out += Indent(4) + "beam_angle_deg: " + YamlNumber(l.BeamAngleRad() * kRadToDeg) + "\n";
    out += Indent(4) + "radius_m: " + YamlNumber(l.radius_m) + "\n";
  }
  if (truth.hand_eye) {
    const TruthHandEye& h = *truth.hand_eye;
    out += "hand_eye:\n";
    out += "  begin_ns: " + std::to_string(h.begin_ns) + "\n";
    out += "  end_ns: " + std::to_string(h.end_ns) + "\n";
    out += "  T_world_pattern: " + YamlPose(h.T_world_pattern) + "\n";
    out += "  pattern_seen_by: " + YamlIdList(h.pattern_seen_by) + "\n";
    out += h.stations.empty() ? "  stations: []\n" : "  stations:\n";
    for (std::size_t i = 0; i < h.stations.size(); ++i) {
      out += StationYaml(h.stations[i], 4);
      const bool sees = i < h.probe_sees_pattern.size() && h.probe_sees_pattern[i];
      out += std::string("      probe_sees_pattern: ") + (sees ? "true" : "false") + "\n";
    }
  }
  return out;
}

Truth ParseTruth(const std::string& yaml_text, const std::string& file_name_for_errors) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name_for_errors);
  const YamlNode root = doc.Root();
  CheckFormat(root, kTruthFormat);
  root.CheckKeys({"format", "scenario", "seed", "cameras", "pattern", "T_rig_cam", "radiometric_alpha",
                  "calibration_views", "probes", "lamps", "hand_eye"});
  Truth truth;
  truth.scenario = root.OptionalString("scenario", "");
  truth.seed = ReadUint64(root.Required("seed"));
  for (const YamlNode& c : root.Required("cameras").Elements()) truth.cameras.push_back(ParseCamera(c));
  truth.pattern = ReadPattern(root.Required("pattern"));
  truth.T_rig_cam = ParsePoseNode(root.Required("T_rig_cam"));
  truth.radiometric_alpha = root.Required("radiometric_alpha").AsDouble();
  if (const std::optional<YamlNode> views = root.Optional("calibration_views")) {
    for (const YamlNode& v : views->Elements())
      truth.views.push_back(ParseView(v, static_cast<int>(truth.views.size())));
  }
  if (const std::optional<YamlNode> probes = root.Optional("probes")) {
    for (const YamlNode& p : probes->Elements())
      truth.probes.push_back(ParseProbe(p, static_cast<int>(truth.probes.size())));
  }
  if (const std::optional<YamlNode> lamps = root.Optional("lamps")) {
    for (const YamlNode& l : lamps->Elements()) truth.lamps.push_back(ParseLamp(l));
  }
  if (const std::optional<YamlNode> h = root.Optional("hand_eye")) truth.hand_eye = ParseHandEye(*h);
  return truth;
}

Truth ReadTruth(const std::filesystem::path& path) { return ParseTruth(ReadTextFile(path), path.string()); }

void WriteTruth(const Truth& truth, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, TruthToYaml(truth));
}

}  // namespace lightcap::session
