// YAML field readers and byte-stable writers for the session files and the scenario file.
#include "common/session/yaml_fields.h"

#include "common/studio/studio_yaml_nodes.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

namespace lightcap::session {
namespace {

template <typename Int>
Int ReadInteger(const YamlNode& node, const char* range_name) {
  const std::string text = node.AsString();
  std::string_view s = text;
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  Int value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (!s.empty() && end == s.data() + s.size()) {
    if (ec == std::errc()) return value;
    if (ec == std::errc::result_out_of_range)
      node.Fail(std::string("integer out of range (") + range_name + "): '" + text + "'");
  }
  node.Fail("expected an integer, got '" + text + "'");
}

}  // namespace

int64_t ReadInt64(const YamlNode& node) { return ReadInteger<int64_t>(node, "64-bit signed"); }
uint64_t ReadUint64(const YamlNode& node) { return ReadInteger<uint64_t>(node, "64-bit unsigned"); }

Eigen::Vector2d ReadVector2(const YamlNode& node) {
  const std::vector<double> v = node.AsDoubles(2);
  return Eigen::Vector2d(v[0], v[1]);
}

Eigen::Vector3d ReadVector3(const YamlNode& node) {
  const std::vector<double> v = node.AsDoubles(3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

CameraIntrinsics ReadIntrinsics(const YamlNode& node, bool params_required) {
  CameraIntrinsics in = ParseIntrinsicsNode(node, params_required);
  node.Required("image_width").AsIntInRange(1, 100000);
  node.Required("image_height").AsIntInRange(1, 100000);
  if (const std::optional<YamlNode> params = node.Optional("params")) {
    std::string why;
    if (!ValidateIntrinsics(in, &why)) params->Fail(why);
  }
  return in;
}

CalibrationPattern ReadPattern(const YamlNode& node) {
  const CalibrationPattern p = ParsePatternNode(node);
  Studio probe_studio;  // FindStudioProblem checks the pattern rules; it needs one camera to get that far
  probe_studio.cameras.emplace_back();
  probe_studio.cameras.back().id = "c";
  probe_studio.cameras.back().intrinsics.width = 1;
  probe_studio.cameras.back().intrinsics.height = 1;
  probe_studio.pattern = p;
  if (const std::optional<StudioProblem> problem = FindStudioProblem(probe_studio)) {
    const std::string prefix = "pattern.";
    const std::string field = problem->field.rfind(prefix, 0) == 0 ? problem->field.substr(prefix.size()) : "";
    const std::optional<YamlNode> child = field.empty() ? std::nullopt : node.Optional(field);
    (child ? *child : node).Fail(problem->problem);
  }
  return p;
}

std::vector<std::string> ReadStrings(const YamlNode& node) {
  std::vector<std::string> out;
  for (const YamlNode& e : node.Elements()) out.push_back(e.AsNonEmptyString());
  return out;
}

void CheckFormat(const YamlNode& root, std::string_view expected) {
  if (!root.IsMap()) root.Fail("expected a map starting with format: " + std::string(expected));
  const YamlNode node = root.Required("format");
  const std::string text = node.AsString();
  if (text != expected) node.Fail("expected '" + std::string(expected) + "', got '" + text + "'");
}

std::string YamlNumber(double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", value);
  std::string s(buf);
  const std::size_t e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

std::string YamlQuoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", static_cast<unsigned char>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string YamlNumbers(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i == 0 ? "" : ", ") + YamlNumber(values[i]);
  return out + "]";
}

std::string YamlVector(const Eigen::Vector3d& v) { return YamlNumbers({v.x(), v.y(), v.z()}); }

std::string YamlIdList(const std::vector<std::string>& ids) {
  std::string out = "[";
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i == 0 ? "" : ", ") + ids[i];
  return out + "]";
}

std::string YamlPose(const Rigid3d& pose) {
  Eigen::Quaterniond q = pose.rotation;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the same rotation; w ≥ 0 reads better
  return "{rotation_wxyz: " + YamlNumbers({q.w(), q.x(), q.y(), q.z()}) +
         ", translation_m: " + YamlVector(pose.translation) + "}";
}

std::string YamlIntrinsics(const CameraIntrinsics& in) {
  std::string out = "{model: " + std::string(CameraModelName(in.model)) + ", image_width: " + std::to_string(in.width) +
                    ", image_height: " + std::to_string(in.height);
  if (!in.params.empty()) out += ", params: " + YamlNumbers(in.params);
  return out + "}";
}

std::string YamlPattern(const CalibrationPattern& p) {
  std::string out = "{kind: " + std::string(PatternKindName(p.kind)) + ", rows: " + std::to_string(p.rows) +
                    ", cols: " + std::to_string(p.cols) + ", spacing_m: " + YamlNumber(p.spacing_m);
  if (p.kind == PatternKind::kAsymmetricCircles) out += ", circle_diameter_m: " + YamlNumber(p.circle_diameter_m);
  return out + "}";
}

}  // namespace lightcap::session
