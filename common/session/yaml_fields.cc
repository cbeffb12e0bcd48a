// YAML field readers and byte-stable writers for the session files and the scenario file.
#include "common/session/yaml_fields.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

namespace lightcap::session {
namespace {

// Same tolerances as studio.yaml (common/studio/studio_yaml.cc): a hand-typed quaternion with four decimals
// has a norm within ~1e-4 of 1; a matrix typed with ~7 digits is orthonormal to ~1e-7.
constexpr double kQuaternionNormTolerance = 1e-3;
constexpr double kMatrixOrthonormalTolerance = 1e-6;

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

Rigid3d ReadPose(const YamlNode& node) {
  node.CheckKeys({"rotation_wxyz", "translation_m", "matrix"});
  const bool has_quaternion = node.Has("rotation_wxyz");
  const bool has_matrix = node.Has("matrix");
  if (has_quaternion == has_matrix) {
    node.Fail(has_matrix ? "give either rotation_wxyz + translation_m or matrix, not both"
                         : "missing the pose: give rotation_wxyz + translation_m, or matrix");
  }
  if (has_quaternion) {
    const YamlNode q_node = node.Required("rotation_wxyz");
    const std::vector<double> q = q_node.AsDoubles(4);
    const Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
    if (std::abs(quaternion.norm() - 1.0) > kQuaternionNormTolerance) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.9g", quaternion.norm());
      q_node.Fail(std::string("quaternion norm ") + buf + " is not 1 (within 1e-3); the order is w x y z");
    }
    Rigid3d pose(quaternion, ReadVector3(node.Required("translation_m")));
    // A quaternion written from a unit one (17 digits) is unit to rounding: keep its bits, so that a file
    // written by lightcap reads back bit-identical (normalising again would move the last bits).
    if (std::abs(quaternion.squaredNorm() - 1.0) <= 8 * std::numeric_limits<double>::epsilon()) {
      pose.rotation = quaternion;
    }
    return pose;
  }
  if (const std::optional<YamlNode> t = node.Optional("translation_m")) {
    t->Fail("not used with matrix (the matrix holds the translation)");
  }
  const YamlNode m_node = node.Required("matrix");
  const std::vector<double> m = m_node.AsDoubles(16);
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) matrix(r, c) = m[static_cast<std::size_t>(4 * r + c)];
  }
  Rigid3d pose;
  std::string why;
  if (!Rigid3d::FromMatrix4(matrix, &pose, &why, kMatrixOrthonormalTolerance)) m_node.Fail(why);
  return pose;
}

CameraIntrinsics ReadIntrinsics(const YamlNode& node, bool params_required) {
  node.CheckKeys({"model", "image_width", "image_height", "params"});
  CameraIntrinsics in;
  const YamlNode model_node = node.Required("model");
  const std::string model_name = model_node.AsString();
  const std::optional<CameraModel> model = CameraModelFromName(model_name);
  if (!model) model_node.Fail("unknown camera model '" + model_name + "' (allowed: " + KnownCameraModelNames() + ")");
  in.model = *model;
  in.width = node.Required("image_width").AsIntInRange(1, 100000);
  in.height = node.Required("image_height").AsIntInRange(1, 100000);
  const std::optional<YamlNode> params = params_required ? node.Required("params") : node.Optional("params");
  if (params) {
    const std::size_t n = static_cast<std::size_t>(CameraModelNumParams(in.model));
    if (!params->IsSequence() || params->raw().size() != n) {
      params->Fail("expected " + std::to_string(n) + " numbers (" + std::string(CameraParamOrder(in.model)) + ") for " +
                   model_name + ", got " +
                   (params->IsSequence() ? std::to_string(params->raw().size()) : std::string("no sequence")));
    }
    in.params = params->AsDoubles(n);
    std::string why;
    if (!ValidateIntrinsics(in, &why)) params->Fail(why);
  }
  return in;
}

CalibrationPattern ReadPattern(const YamlNode& node) {
  node.CheckKeys({"kind", "rows", "cols", "spacing_m", "circle_diameter_m"});
  CalibrationPattern p;
  p.kind = node.Required("kind").AsChoice({"asymmetric_circles", "chessboard"}) == 0 ? PatternKind::kAsymmetricCircles
                                                                                     : PatternKind::kChessboard;
  p.rows = node.Required("rows").AsInt();
  p.cols = node.Required("cols").AsInt();
  p.spacing_m = node.Required("spacing_m").AsDouble();
  if (p.kind == PatternKind::kAsymmetricCircles) p.circle_diameter_m = node.Required("circle_diameter_m").AsDouble();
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
