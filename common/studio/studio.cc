// Studio description types: names, pattern geometry, lookups and the validity rules.
#include "common/studio/studio.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace lightcap {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// Rotation invariant tolerance (see studio.h).
constexpr double kRotationTolerance = 1e-9;
// A marker layout thinner than this about one line leaves the roll about that line unobservable at the
// millimetre precision of triangulated markers (docs/formats.md, Rig).
constexpr double kMinMarkerSpreadM = 1e-3;
constexpr int kMaxImageSide = 100000;
constexpr int kMaxPatternSide = 1000;  // far beyond printable targets; keeps rows·cols in int range
constexpr std::size_t kMaxIdLength = 64;
constexpr std::string_view kZ85Alphabet =
    "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";

// Numbers in messages: 6 significant digits read better than the 17 a double may need.
std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string Deg(double rad) { return Num(rad * kRadToDeg); }

std::string Index(std::string_view base, std::size_t i) { return std::string(base) + "[" + std::to_string(i) + "]"; }

// Why `id` is not a valid id, or empty.
std::string IdProblem(const std::string& id) {
  if (id.empty()) return "must not be empty";
  if (id.size() > kMaxIdLength) return "longer than " + std::to_string(kMaxIdLength) + " characters";
  for (char c : id) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
    if (!ok) return "'" + id + "' has the character '" + std::string(1, c) + "' (allowed: letters, digits, _ - .)";
  }
  return "";
}

bool AllFinite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// Whether x lies on the half-open circular arc [lo, hi) (all in [0, 2π)).
bool OnArc(double x, double lo, double hi) { return lo <= hi ? (x >= lo && x < hi) : (x >= lo || x < hi); }

std::optional<StudioProblem> Problem(std::string field, std::string problem) {
  return StudioProblem{std::move(field), std::move(problem)};
}

std::optional<StudioProblem> CameraProblem(const Studio& studio, std::size_t index) {
  const StudioCamera& cam = studio.cameras[index];
  const std::string base = Index("cameras", index);
  if (std::string why = IdProblem(cam.id); !why.empty()) return Problem(base + ".id", why);
  for (std::size_t j = 0; j < index; ++j) {
    if (studio.cameras[j].id == cam.id) {
      return Problem(base + ".id", "duplicate camera id '" + cam.id + "' (also cameras[" + std::to_string(j) + "])");
    }
  }
  if (cam.role == CameraRole::kPrincipal || cam.role == CameraRole::kProbe) {
    for (std::size_t j = 0; j < index; ++j) {
      if (studio.cameras[j].role == cam.role) {
        return Problem(base + ".role", "a second " + std::string(CameraRoleName(cam.role)) + " camera (first: '" +
                                           studio.cameras[j].id + "'); a studio has at most one");
      }
    }
  }
  const CameraIntrinsics& in = cam.intrinsics;
  if (in.width < 1 || in.width > kMaxImageSide) {
    return Problem(base + ".intrinsics.image_width",
                   "must be in [1, " + std::to_string(kMaxImageSide) + "] px, got " + std::to_string(in.width));
  }
  if (in.height < 1 || in.height > kMaxImageSide) {
    return Problem(base + ".intrinsics.image_height",
                   "must be in [1, " + std::to_string(kMaxImageSide) + "] px, got " + std::to_string(in.height));
  }
  if (!in.params.empty()) {
    const std::size_t n = static_cast<std::size_t>(CameraModelNumParams(in.model));
    if (in.params.size() != n) {
      return Problem(base + ".intrinsics.params", "expected " + std::to_string(n) + " parameters (" +
                                                      std::string(CameraParamOrder(in.model)) + "), got " +
                                                      std::to_string(in.params.size()));
    }
    if (!AllFinite(in.params)) return Problem(base + ".intrinsics.params", "parameters must be finite");
    if (!(in.params[0] > 0.0) || !(in.params[1] > 0.0)) {
      return Problem(base + ".intrinsics.params",
                     "fx and fy must be > 0 px, got " + Num(in.params[0]) + " and " + Num(in.params[1]));
    }
  }
  if (cam.T_world_cam) {
    if (cam.role == CameraRole::kProbe) {
      return Problem(base + ".T_world_cam", "the probe camera moves: its pose comes from the rig (rig.T_rig_cam)");
    }
    if (std::string why; !IsValidPose(*cam.T_world_cam, &why)) return Problem(base + ".T_world_cam", why);
  }
  if (!cam.unit_id.empty()) {
    if (cam.role == CameraRole::kProbe) {
      return Problem(base + ".unit_id", "only witness and principal cameras are streamed by an edge unit");
    }
    if (std::string why = IdProblem(cam.unit_id); !why.empty()) return Problem(base + ".unit_id", why);
  }
  if (!cam.curve_public_key.empty()) {
    if (cam.unit_id.empty()) return Problem(base + ".curve_public_key", "a key needs the camera's unit_id");
    if (!IsZ85Key(cam.curve_public_key)) {
      return Problem(base + ".curve_public_key", "expected 40 characters of Z85, got " +
                                                     std::to_string(cam.curve_public_key.size()) + " characters" +
                                                     (cam.curve_public_key.size() == 40 ? " outside Z85" : ""));
    }
    for (std::size_t j = 0; j < index; ++j) {
      const StudioCamera& other = studio.cameras[j];
      if (other.unit_id == cam.unit_id && !other.curve_public_key.empty() &&
          other.curve_public_key != cam.curve_public_key) {
        return Problem(base + ".curve_public_key",
                       "unit '" + cam.unit_id + "' has a different key on camera '" + other.id + "'");
      }
    }
  }
  return std::nullopt;
}

std::optional<StudioProblem> PatternProblem(const CalibrationPattern& p) {
  if (p.rows < 2 || p.rows > kMaxPatternSide) {
    return Problem("pattern.rows",
                   "must be in [2, " + std::to_string(kMaxPatternSide) + "], got " + std::to_string(p.rows));
  }
  if (p.cols < 2 || p.cols > kMaxPatternSide) {
    return Problem("pattern.cols",
                   "must be in [2, " + std::to_string(kMaxPatternSide) + "], got " + std::to_string(p.cols));
  }
  if (!std::isfinite(p.spacing_m) || !(p.spacing_m > 0.0)) {
    return Problem("pattern.spacing_m", "must be > 0 m, got " + Num(p.spacing_m));
  }
  if (p.kind == PatternKind::kAsymmetricCircles) {
    const double nearest = std::sqrt(2.0) * p.spacing_m;
    if (!std::isfinite(p.circle_diameter_m) || !(p.circle_diameter_m > 0.0) || !(p.circle_diameter_m < nearest)) {
      return Problem("pattern.circle_diameter_m",
                     "must be in (0, " + Num(nearest) + ") m (√2·spacing_m), got " + Num(p.circle_diameter_m));
    }
  } else if (p.circle_diameter_m != 0.0) {
    return Problem("pattern.circle_diameter_m", "only for kind asymmetric_circles");
  }
  return std::nullopt;
}

std::optional<StudioProblem> RigProblem(const Studio& studio) {
  const Rig& rig = *studio.rig;
  if (studio.CamerasWithRole(CameraRole::kProbe).empty()) {
    return Problem("rig", "a rig carries the probe camera, but no camera has role 'probe'");
  }
  if (rig.color_classes.empty()) return Problem("rig.color_classes", "at least one colour class is needed");
  for (std::size_t i = 0; i < rig.color_classes.size(); ++i) {
    const MarkerColorClass& c = rig.color_classes[i];
    const std::string base = Index("rig.color_classes", i);
    if (c.name.empty()) return Problem(base + ".name", "must not be empty");
    for (std::size_t j = 0; j < i; ++j) {
      if (rig.color_classes[j].name == c.name) {
        return Problem(base + ".name",
                       "duplicate colour class '" + c.name + "' (also rig.color_classes[" + std::to_string(j) + "])");
      }
    }
    const auto in_circle = [](double h) { return std::isfinite(h) && h >= 0.0 && h < kTwoPi; };
    if (!in_circle(c.hue_min_rad) || !in_circle(c.hue_max_rad)) {
      return Problem(base + ".hue_deg",
                     "each must be in [0, 360) deg, got [" + Deg(c.hue_min_rad) + ", " + Deg(c.hue_max_rad) + "]");
    }
    if (c.hue_min_rad == c.hue_max_rad) return Problem(base + ".hue_deg", "the range is empty (min = max)");
    for (std::size_t j = 0; j < i; ++j) {
      const MarkerColorClass& o = rig.color_classes[j];
      if (OnArc(c.hue_min_rad, o.hue_min_rad, o.hue_max_rad) || OnArc(o.hue_min_rad, c.hue_min_rad, c.hue_max_rad)) {
        return Problem(base + ".hue_deg", "[" + Deg(c.hue_min_rad) + ", " + Deg(c.hue_max_rad) +
                                              ") overlaps colour class '" + o.name + "' [" + Deg(o.hue_min_rad) + ", " +
                                              Deg(o.hue_max_rad) + ")");
      }
    }
    const auto unit = [](double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; };
    if (!unit(c.min_saturation))
      return Problem(base + ".min_saturation", "must be in [0, 1], got " + Num(c.min_saturation));
    if (!unit(c.min_value)) return Problem(base + ".min_value", "must be in [0, 1], got " + Num(c.min_value));
    if (c.rgb_linear && !(unit(c.rgb_linear->x()) && unit(c.rgb_linear->y()) && unit(c.rgb_linear->z()))) {
      return Problem(base + ".rgb_linear", "each component must be in [0, 1]");
    }
  }
  if (rig.markers.size() < 3) {
    return Problem("rig.markers", "at least 3 markers are needed, got " + std::to_string(rig.markers.size()));
  }
  for (std::size_t i = 0; i < rig.markers.size(); ++i) {
    const RigMarker& m = rig.markers[i];
    const std::string base = Index("rig.markers", i);
    if (std::string why = IdProblem(m.id); !why.empty()) return Problem(base + ".id", why);
    if (rig.FindColorClass(m.color_class) == nullptr) {
      std::string known;
      for (const MarkerColorClass& c : rig.color_classes) known += (known.empty() ? "" : ", ") + c.name;
      return Problem(base + ".color_class",
                     "unknown colour class '" + m.color_class + "' (rig.color_classes: " + known + ")");
    }
    if (!m.position_rig_m.allFinite()) return Problem(base + ".position_rig_m", "must be finite");
    if (!std::isfinite(m.diameter_m) || !(m.diameter_m > 0.0)) {
      return Problem(base + ".diameter_m", "must be > 0 m, got " + Num(m.diameter_m));
    }
    for (std::size_t j = 0; j < i; ++j) {
      const RigMarker& o = rig.markers[j];
      if (o.id == m.id) {
        return Problem(base + ".id",
                       "duplicate marker id '" + m.id + "' (also rig.markers[" + std::to_string(j) + "])");
      }
      const double d = (o.position_rig_m - m.position_rig_m).norm();
      if (d < 0.5 * (o.diameter_m + m.diameter_m)) {
        return Problem(base + ".position_rig_m", "overlaps marker '" + o.id + "' (centres " + Num(d) + " m apart)");
      }
    }
  }
  // Collinearity: the farthest pair spans the line; some marker must be ≥ kMinMarkerSpreadM off it.
  std::size_t a = 0, b = 1;
  double far = -1.0;
  for (std::size_t i = 0; i < rig.markers.size(); ++i) {
    for (std::size_t j = i + 1; j < rig.markers.size(); ++j) {
      const double d = (rig.markers[i].position_rig_m - rig.markers[j].position_rig_m).norm();
      if (d > far) {
        far = d;
        a = i;
        b = j;
      }
    }
  }
  const Eigen::Vector3d pa = rig.markers[a].position_rig_m;
  const Eigen::Vector3d dir = (rig.markers[b].position_rig_m - pa).normalized();
  double spread = 0.0;
  for (const RigMarker& m : rig.markers) {
    const Eigen::Vector3d v = m.position_rig_m - pa;
    spread = std::max(spread, (v - v.dot(dir) * dir).norm());
  }
  if (spread < kMinMarkerSpreadM) {
    return Problem("rig.markers", "the markers are (nearly) collinear: all within " + Num(spread) +
                                      " m of one line (need ≥ 0.001 m off it)");
  }
  if (rig.T_rig_cam) {
    if (std::string why; !IsValidPose(*rig.T_rig_cam, &why)) return Problem("rig.T_rig_cam", why);
  }
  if (rig.T_rig_cam_sigma) {
    if (!rig.T_rig_cam) return Problem("rig.T_rig_cam_sigma", "given without rig.T_rig_cam");
    const PoseSigma& s = *rig.T_rig_cam_sigma;
    if (!std::isfinite(s.rotation_rad) || !(s.rotation_rad > 0.0)) {
      return Problem("rig.T_rig_cam_sigma.rotation_deg", "must be > 0 deg, got " + Deg(s.rotation_rad));
    }
    if (!std::isfinite(s.translation_m) || !(s.translation_m > 0.0)) {
      return Problem("rig.T_rig_cam_sigma.translation_m", "must be > 0 m, got " + Num(s.translation_m));
    }
  }
  return std::nullopt;
}

}  // namespace

std::string_view CameraRoleName(CameraRole role) {
  switch (role) {
    case CameraRole::kWitness:
      return "witness";
    case CameraRole::kPrincipal:
      return "principal";
    case CameraRole::kProbe:
      return "probe";
  }
  return "witness";
}

std::optional<CameraRole> CameraRoleFromName(std::string_view name) {
  for (CameraRole r : {CameraRole::kWitness, CameraRole::kPrincipal, CameraRole::kProbe}) {
    if (CameraRoleName(r) == name) return r;
  }
  return std::nullopt;
}

std::string KnownCameraRoleNames() { return "witness, principal, probe"; }

std::string_view CameraParamOrder(const CameraModel& model) {
  return std::visit(
      [](const auto& m) -> std::string_view {
        return std::decay_t<decltype(m)>::kParamOrder;
      },
      model);
}

std::string_view PatternKindName(PatternKind kind) {
  return kind == PatternKind::kChessboard ? "chessboard" : "asymmetric_circles";
}

std::string PatternSizeText(int rows, int cols) { return std::to_string(rows) + "x" + std::to_string(cols); }

std::optional<PatternKind> PatternKindFromName(std::string_view name) {
  if (name == "asymmetric_circles") return PatternKind::kAsymmetricCircles;
  if (name == "chessboard") return PatternKind::kChessboard;
  return std::nullopt;
}

std::vector<Eigen::Vector3d> CalibrationPattern::ObjectPoints() const {
  std::vector<Eigen::Vector3d> p_pattern;
  if (rows <= 0 || cols <= 0) return p_pattern;
  p_pattern.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double x = kind == PatternKind::kAsymmetricCircles ? (2 * j + i % 2) * spacing_m : j * spacing_m;
      p_pattern.emplace_back(x, i * spacing_m, 0.0);
    }
  }
  return p_pattern;
}

bool MarkerColorClass::HueInRange(double hue_rad) const {
  double h = std::fmod(hue_rad, kTwoPi);
  if (h < 0.0) h += kTwoPi;
  if (h >= kTwoPi) h = 0.0;  // fmod of a tiny negative number plus 2π can round up to 2π
  return OnArc(h, hue_min_rad, hue_max_rad);
}

bool MarkerColorClass::Contains(double hue_rad, double saturation, double value) const {
  return saturation >= min_saturation && value >= min_value && HueInRange(hue_rad);
}

const MarkerColorClass* Rig::FindColorClass(std::string_view name) const {
  for (const MarkerColorClass& c : color_classes) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

const StudioCamera* Studio::FindCamera(std::string_view id) const {
  for (const StudioCamera& c : cameras) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

std::vector<const StudioCamera*> Studio::CamerasWithRole(CameraRole role) const {
  std::vector<const StudioCamera*> out;
  for (const StudioCamera& c : cameras) {
    if (c.role == role) out.push_back(&c);
  }
  return out;
}

bool IsValidPose(const Rigid3d& pose, std::string* why) {
  const auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite()) {
    return fail("the pose has non-finite entries");
  }
  const double error = std::abs(pose.rotation.norm() - 1.0);
  if (error > kRotationTolerance) {
    return fail("the rotation quaternion is not unit (|‖q‖ − 1| = " + Num(error) + " > 1e-9)");
  }
  return true;
}

bool IsZ85Key(std::string_view key) {
  if (key.size() != 40) return false;
  for (char c : key) {
    if (kZ85Alphabet.find(c) == std::string_view::npos) return false;
  }
  return true;
}

std::optional<StudioProblem> FindStudioProblem(const Studio& studio) {
  if (studio.version != Studio::kFormatVersion) {
    return Problem("format", "unsupported version " + std::to_string(studio.version) + " (this build reads " +
                                 std::to_string(Studio::kFormatVersion) + ")");
  }
  if (studio.cameras.empty()) return Problem("cameras", "at least one camera is needed");
  for (std::size_t i = 0; i < studio.cameras.size(); ++i) {
    if (auto p = CameraProblem(studio, i)) return p;
  }
  if (auto p = PatternProblem(studio.pattern)) return p;
  if (studio.rig) {
    if (auto p = RigProblem(studio)) return p;
  }
  if (studio.radiometric_alpha) {
    if (!std::isfinite(*studio.radiometric_alpha)) return Problem("radiometric_alpha", "must be finite");
    if (studio.CamerasWithRole(CameraRole::kProbe).empty()) {
      return Problem("radiometric_alpha", "describes the probe lens, but no camera has role 'probe'");
    }
  }
  return std::nullopt;
}

}  // namespace lightcap
