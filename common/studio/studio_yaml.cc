// studio.yaml reader (strict, one-line errors) and writer (shortest exact numbers).
#include "common/studio/studio_yaml.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/SVD>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <system_error>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/studio/studio_yaml_nodes.h"

namespace lightcap {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// A hand-typed quaternion with four decimals has a norm within ~1e-4 of 1; a wrong digit is off by more.
constexpr double kQuaternionNormTolerance = 1e-3;
// A 4x4 matrix typed or exported with ~7 digits is orthonormal to ~1e-7; it is projected onto SO(3).
constexpr double kMatrixOrthonormalTolerance = 1e-6;
// A matrix orthonormal to rounding (|RᵀR − I| within ~4.5 ε, the rounding of one entry of RᵀR) is kept bit for
// bit; anything less exact is replaced by its nearest rotation, so that it round-trips through a quaternion.
constexpr double kOrthonormalToRounding = 1e-15;

double DegToRad(double deg) { return deg * kDegToRad; }

// ---------------------------------------------------------------------------------------------------------
// Reading

StudioCamera ParseCamera(const YamlNode& node) {
  node.CheckKeys({"id", "role", "intrinsics", "T_world_cam", "unit_id", "curve_public_key"});
  StudioCamera cam;
  cam.id = node.Required("id").AsString();
  const YamlNode role_node = node.Required("role");
  const std::string role_name = role_node.AsString();
  const std::optional<CameraRole> role = CameraRoleFromName(role_name);
  if (!role) role_node.Fail("unknown camera role '" + role_name + "' (allowed: " + KnownCameraRoleNames() + ")");
  cam.role = *role;
  cam.intrinsics = ParseIntrinsicsNode(node.Required("intrinsics"), /*params_required=*/false);
  if (const std::optional<YamlNode> pose = node.Optional("T_world_cam")) cam.T_world_cam = ParsePoseNode(*pose);
  cam.unit_id = node.OptionalString("unit_id", "");
  cam.curve_public_key = node.OptionalString("curve_public_key", "");
  return cam;
}

MarkerColorClass ParseColorClass(const YamlNode& node) {
  node.CheckKeys({"name", "hue_deg", "min_saturation", "min_value", "rgb_linear"});
  MarkerColorClass c;
  c.name = node.Required("name").AsString();
  const std::vector<double> hue = node.Required("hue_deg").AsDoubles(2);
  c.hue_min_rad = DegToRad(hue[0]);
  c.hue_max_rad = DegToRad(hue[1]);
  c.min_saturation = node.OptionalDouble("min_saturation", c.min_saturation);
  c.min_value = node.OptionalDouble("min_value", c.min_value);
  if (const std::optional<YamlNode> rgb = node.Optional("rgb_linear")) {
    const std::vector<double> v = rgb->AsDoubles(3);
    c.rgb_linear = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  return c;
}

RigMarker ParseMarker(const YamlNode& node) {
  node.CheckKeys({"id", "color_class", "position_rig_m", "diameter_m"});
  RigMarker m;
  m.id = node.Required("id").AsString();
  m.color_class = node.Required("color_class").AsString();
  const std::vector<double> p = node.Required("position_rig_m").AsDoubles(3);
  m.position_rig_m = Eigen::Vector3d(p[0], p[1], p[2]);
  m.diameter_m = node.Required("diameter_m").AsDouble();
  return m;
}

Rig ParseRig(const YamlNode& node) {
  node.CheckKeys({"color_classes", "markers", "T_rig_cam", "T_rig_cam_sigma"});
  Rig rig;
  for (const YamlNode& c : node.Required("color_classes").Elements()) rig.color_classes.push_back(ParseColorClass(c));
  for (const YamlNode& m : node.Required("markers").Elements()) rig.markers.push_back(ParseMarker(m));
  if (const std::optional<YamlNode> pose = node.Optional("T_rig_cam")) rig.T_rig_cam = ParsePoseNode(*pose);
  if (const std::optional<YamlNode> sigma = node.Optional("T_rig_cam_sigma")) {
    sigma->CheckKeys({"rotation_deg", "translation_m"});
    PoseSigma s;
    s.rotation_rad = DegToRad(sigma->Required("rotation_deg").AsDouble());
    s.translation_m = sigma->Required("translation_m").AsDouble();
    rig.T_rig_cam_sigma = s;
  }
  return rig;
}

int ParseFormatVersion(const YamlNode& root) {
  const YamlNode node = root.Required("format");
  const std::string text = node.AsString();
  constexpr std::string_view kPrefix = "lightcap.studio/";
  if (text.compare(0, kPrefix.size(), kPrefix) != 0) {
    node.Fail("expected '" + std::string(kStudioFormat) + "', got '" + text + "' (not a studio description)");
  }
  int version = 0;
  const char* begin = text.data() + kPrefix.size();
  const char* end = text.data() + text.size();
  const auto [stop, ec] = std::from_chars(begin, end, version);
  if (ec != std::errc() || stop != end || begin == end) {
    node.Fail("expected '" + std::string(kStudioFormat) + "', got '" + text + "'");
  }
  if (version != Studio::kFormatVersion) {
    node.Fail("unsupported version " + std::to_string(version) + " of lightcap.studio (this build reads " +
              std::to_string(Studio::kFormatVersion) + ")");
  }
  return version;
}

// ---------------------------------------------------------------------------------------------------------
// Writing

std::string Num(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general);
  std::string s = ec == std::errc() ? std::string(buf, end) : std::to_string(v);
  // "1e-05" → "1.0e-05": YAML 1.1 readers (PyYAML) take a float only with a '.' in it.
  const std::size_t e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

// The shortest degrees text that DegToRad maps back to exactly `rad`.
std::string DegText(double rad) {
  const double deg = rad * kRadToDeg;
  for (int digits = 1; digits <= 17; ++digits) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*g", digits, deg);
    double parsed = 0.0;
    std::from_chars(buf, buf + std::strlen(buf), parsed);
    if (DegToRad(parsed) == rad) return Num(parsed);
  }
  // No decimal maps back exactly (double rounding in the product): try the neighbouring doubles.
  double candidate = deg;
  for (int step = 0; step < 4; ++step) {
    for (double c : {std::nextafter(candidate, 1e300), std::nextafter(candidate, -1e300)}) {
      if (DegToRad(c) == rad) return Num(c);
    }
    candidate = std::nextafter(candidate, 1e300);
  }
  return Num(deg);
}

void EmitNumbers(YAML::Emitter& out, const std::vector<double>& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) out << Num(v);
  out << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const Rigid3d& pose) {
  Eigen::Quaterniond q = pose.rotation;
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the same rotation; w ≥ 0 reads better
  const Eigen::Vector3d t = pose.translation;
  out << YAML::BeginMap;
  out << YAML::Key << "rotation_wxyz" << YAML::Value;
  EmitNumbers(out, {q.w(), q.x(), q.y(), q.z()});
  out << YAML::Key << "translation_m" << YAML::Value;
  EmitNumbers(out, {t.x(), t.y(), t.z()});
  out << YAML::EndMap;
}

void EmitCamera(YAML::Emitter& out, const StudioCamera& cam) {
  out << YAML::BeginMap;
  out << YAML::Key << "id" << YAML::Value << cam.id;
  out << YAML::Key << "role" << YAML::Value << std::string(CameraRoleName(cam.role));
  if (!cam.unit_id.empty()) out << YAML::Key << "unit_id" << YAML::Value << cam.unit_id;
  if (!cam.curve_public_key.empty()) {
    out << YAML::Key << "curve_public_key" << YAML::Value << YAML::DoubleQuoted << cam.curve_public_key;
  }
  out << YAML::Key << "intrinsics" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << std::string(CameraModelName(cam.intrinsics.model));
  out << YAML::Key << "image_width" << YAML::Value << cam.intrinsics.width;
  out << YAML::Key << "image_height" << YAML::Value << cam.intrinsics.height;
  if (!cam.intrinsics.params.empty()) {
    out << YAML::Key << "params" << YAML::Value;
    EmitNumbers(out, cam.intrinsics.params);
  }
  out << YAML::EndMap;
  if (cam.T_world_cam) {
    out << YAML::Key << "T_world_cam" << YAML::Value;
    EmitPose(out, *cam.T_world_cam);
  }
  out << YAML::EndMap;
}

void EmitRig(YAML::Emitter& out, const Rig& rig) {
  out << YAML::BeginMap;
  out << YAML::Key << "color_classes" << YAML::Value << YAML::BeginSeq;
  for (const MarkerColorClass& c : rig.color_classes) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << c.name;
    out << YAML::Key << "hue_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq << DegText(c.hue_min_rad)
        << DegText(c.hue_max_rad) << YAML::EndSeq;
    out << YAML::Key << "min_saturation" << YAML::Value << Num(c.min_saturation);
    out << YAML::Key << "min_value" << YAML::Value << Num(c.min_value);
    if (c.rgb_linear) {
      out << YAML::Key << "rgb_linear" << YAML::Value;
      EmitNumbers(out, {c.rgb_linear->x(), c.rgb_linear->y(), c.rgb_linear->z()});
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "markers" << YAML::Value << YAML::BeginSeq;
  for (const RigMarker& m : rig.markers) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << m.id;
    out << YAML::Key << "color_class" << YAML::Value << m.color_class;
    out << YAML::Key << "position_rig_m" << YAML::Value;
    EmitNumbers(out, {m.position_rig_m.x(), m.position_rig_m.y(), m.position_rig_m.z()});
    out << YAML::Key << "diameter_m" << YAML::Value << Num(m.diameter_m);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  if (rig.T_rig_cam) {
    out << YAML::Key << "T_rig_cam" << YAML::Value;
    EmitPose(out, *rig.T_rig_cam);
  }
  if (rig.T_rig_cam_sigma) {
    out << YAML::Key << "T_rig_cam_sigma" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "rotation_deg" << YAML::Value << DegText(rig.T_rig_cam_sigma->rotation_rad);
    out << YAML::Key << "translation_m" << YAML::Value << Num(rig.T_rig_cam_sigma->translation_m);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

}  // namespace

Rigid3d ParsePoseNode(const YamlNode& node) {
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
    Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
    const double norm = quaternion.norm();
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.9g", norm);
      q_node.Fail(std::string("quaternion norm ") + buf + " is not 1 (within 1e-3); the order is w x y z");
    }
    const std::vector<double> t = node.Required("translation_m").AsDoubles(3);
    Rigid3d pose(quaternion, Eigen::Vector3d(t[0], t[1], t[2]));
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
  if (m[12] != 0.0 || m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0) {
    m_node.Fail("the last row of the row-major 4x4 matrix must be 0 0 0 1");
  }
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  const double error = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > kMatrixOrthonormalTolerance) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.3g", error);
    m_node.Fail(std::string("the rotation part is not orthonormal (|RᵀR − I| = ") + buf + " > 1e-6)");
  }
  if (r.determinant() <= 0.0) m_node.Fail("the rotation part is a reflection (det < 0)");
  if (error > kOrthonormalToRounding) {
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
    r = svd.matrixU() * svd.matrixV().transpose();
  }
  return Rigid3d(Eigen::Quaterniond(r), Eigen::Vector3d(m[3], m[7], m[11]));
}

CameraIntrinsics ParseIntrinsicsNode(const YamlNode& node, bool params_required) {
  node.CheckKeys({"model", "image_width", "image_height", "params"});
  CameraIntrinsics in;
  const YamlNode model_node = node.Required("model");
  const std::string model_name = model_node.AsString();
  const std::optional<CameraModel> model = CameraModelFromName(model_name);
  if (!model) model_node.Fail("unknown camera model '" + model_name + "' (allowed: " + KnownCameraModelNames() + ")");
  in.model = *model;
  in.width = node.Required("image_width").AsInt();
  in.height = node.Required("image_height").AsInt();
  if (const std::optional<YamlNode> params = params_required ? node.Required("params") : node.Optional("params")) {
    const std::size_t n = static_cast<std::size_t>(CameraModelNumParams(in.model));
    if (!params->IsSequence() || params->raw().size() != n) {
      params->Fail("expected " + std::to_string(n) + " numbers (" + std::string(CameraParamOrder(in.model)) + ") for " +
                   model_name + ", got " +
                   (params->IsSequence() ? std::to_string(params->raw().size()) : std::string("no sequence")));
    }
    in.params = params->AsDoubles(n);
  }
  return in;
}

CalibrationPattern ParsePatternNode(const YamlNode& node) {
  node.CheckKeys({"kind", "rows", "cols", "spacing_m", "circle_diameter_m"});
  CalibrationPattern p;
  const YamlNode kind_node = node.Required("kind");
  p.kind = kind_node.AsChoice({"asymmetric_circles", "chessboard"}) == 0 ? PatternKind::kAsymmetricCircles
                                                                         : PatternKind::kChessboard;
  p.rows = node.Required("rows").AsInt();
  p.cols = node.Required("cols").AsInt();
  p.spacing_m = node.Required("spacing_m").AsDouble();
  if (p.kind == PatternKind::kAsymmetricCircles) {
    p.circle_diameter_m = node.Required("circle_diameter_m").AsDouble();
  } else if (const std::optional<YamlNode> d = node.Optional("circle_diameter_m")) {
    d->Fail("only for kind asymmetric_circles");
  }
  return p;
}

Studio ParseStudio(const std::string& yaml_text, const std::string& file_name_for_errors) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name_for_errors);
  const YamlNode root = doc.Root();
  if (!root.IsMap()) root.Fail("expected a studio description (a map starting with format: lightcap.studio/1)");
  Studio studio;
  studio.version = ParseFormatVersion(root);
  root.CheckKeys({"format", "name", "cameras", "pattern", "rig", "radiometric_alpha"});
  studio.name = root.OptionalString("name", "");
  for (const YamlNode& cam : root.Required("cameras").Elements(1)) studio.cameras.push_back(ParseCamera(cam));
  studio.pattern = ParsePatternNode(root.Required("pattern"));
  if (const std::optional<YamlNode> rig = root.Optional("rig")) studio.rig = ParseRig(*rig);
  if (const std::optional<YamlNode> alpha = root.Optional("radiometric_alpha")) {
    studio.radiometric_alpha = alpha->AsDouble();
  }
  if (const std::optional<StudioProblem> problem = FindStudioProblem(studio))
    doc.FailAt(problem->field, problem->problem);
  return studio;
}

Studio LoadStudio(const std::filesystem::path& path) { return ParseStudio(ReadTextFile(path), path.string()); }

bool TryLoadStudio(const std::filesystem::path& path, Studio* studio, std::string* why) noexcept {
  try {
    *studio = LoadStudio(path);
    return true;
  } catch (const std::exception& e) {
    try {
      if (why != nullptr) *why = e.what();
    } catch (...) {  // out of memory while copying the message: report failure without it
    }
  } catch (...) {
    try {
      if (why != nullptr) *why = path.string() + ": unknown error while reading the studio description";
    } catch (...) {
    }
  }
  return false;
}

std::string StudioToYaml(const Studio& studio) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "lightcap.studio/" + std::to_string(studio.version);
  if (!studio.name.empty()) out << YAML::Key << "name" << YAML::Value << studio.name;
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const StudioCamera& cam : studio.cameras) EmitCamera(out, cam);
  out << YAML::EndSeq;
  const CalibrationPattern& p = studio.pattern;
  out << YAML::Key << "pattern" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << std::string(PatternKindName(p.kind));
  out << YAML::Key << "rows" << YAML::Value << p.rows;
  out << YAML::Key << "cols" << YAML::Value << p.cols;
  out << YAML::Key << "spacing_m" << YAML::Value << Num(p.spacing_m);
  if (p.kind == PatternKind::kAsymmetricCircles) {
    out << YAML::Key << "circle_diameter_m" << YAML::Value << Num(p.circle_diameter_m);
  }
  out << YAML::EndMap;
  if (studio.rig) {
    out << YAML::Key << "rig" << YAML::Value;
    EmitRig(out, *studio.rig);
  }
  if (studio.radiometric_alpha) {
    out << YAML::Key << "radiometric_alpha" << YAML::Value << Num(*studio.radiometric_alpha);
  }
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("StudioToYaml: yaml-cpp emitter failed: " + out.GetLastError());
  return "# lightcap studio description; format: docs/formats.md, \"Studio description\".\n" +
         std::string(out.c_str()) + "\n";
}

void SaveStudio(const Studio& studio, const std::filesystem::path& path) {
  if (const std::optional<StudioProblem> problem = FindStudioProblem(studio)) {
    throw InputError({path.string(), 0, problem->field}, problem->problem + " (not saved)");
  }
  WriteTextFileAtomically(path, StudioToYaml(studio));
}

}  // namespace lightcap
