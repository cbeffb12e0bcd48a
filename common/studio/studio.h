// The fixed set-up of a studio: cameras, calibration pattern, probe rig (docs/formats.md "Studio description").
//
// These are plain value types; a Studio read from studio.yaml has passed FindStudioProblem(). Code that builds a
// Studio itself (sim/, tests) should check it the same way before use. Units are SI inside (metres, radians);
// the file holds degrees where noted. Poses follow DESIGN §3: T_a_b maps frame-b coordinates to frame a.
//
// Pose invariant (every Rigid3d below): finite, and the rotation a unit quaternion (|‖q‖ − 1| ≤ 1e-9). 1e-9
// tolerates the rounding of long chains of products (~1e-13) and still catches a quaternion that is not a rotation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/types.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"

namespace lightcap {

// What a camera is for (DESIGN §1).
enum class CameraRole {
  kWitness,    // fixed camera on an edge unit; sees the pattern and the rig markers
  kPrincipal,  // the film camera; sees the pattern (calibrated with the witnesses)
  kProbe,      // the moving fisheye DSLR carried on the rig; its pose comes from the rig
};

// "witness", "principal", "probe".
std::string_view CameraRoleName(CameraRole role);
std::optional<CameraRole> CameraRoleFromName(std::string_view name);
// "witness, principal, probe": for error messages.
std::string KnownCameraRoleNames();

// The parameter order of a camera model as text, "fx fy cx cy k1 k2 p1 p2 k3": for error messages and files.
// (Kept here until camera_model.h names its parameters.)
std::string_view CameraParamOrder(const CameraModel& model);

// One camera of the studio.
struct StudioCamera {
  // Unique in the studio: letters, digits, '_', '-', '.'; at most 64 characters.
  std::string id;
  CameraRole role = CameraRole::kWitness;
  // Model and image size are always known. intrinsics.params is either empty ("not yet calibrated") or
  // exactly CameraModelNumParams(intrinsics.model) values in the model's order with fx, fy > 0 (pixels).
  CameraIntrinsics intrinsics;
  // Maps camera coordinates (OpenCV frame) to world coordinates; nullopt = not yet calibrated. Never set for
  // the probe camera, which moves (its pose is T_world_rig · Rig::T_rig_cam per probe image).
  std::optional<Rigid3d> T_world_cam;
  // The edge unit that streams this camera (witness cameras only); empty when not streamed. Same characters
  // as `id`.
  std::string unit_id;
  // The unit's CurveZMQ public key, Z85-encoded (40 characters), for authenticating its stream; empty = none.
  // Only with a unit_id; all cameras of one unit carry the same key.
  std::string curve_public_key;

  bool HasIntrinsicParams() const { return !intrinsics.params.empty(); }
};

enum class PatternKind {
  kAsymmetricCircles,  // OpenCV CALIB_CB_ASYMMETRIC_GRID
  kChessboard,         // inner corners of a chessboard
};

// "asymmetric_circles", "chessboard".
std::string_view PatternKindName(PatternKind kind);
std::optional<PatternKind> PatternKindFromName(std::string_view name);
// A pattern's size as lightcap writes it everywhere (messages, `--pattern KIND:ROWSxCOLS:SPACING`): rows x cols,
// e.g. "11x4" for OpenCV's acircles_pattern.png (whose OpenCV patternSize is 4x11, width x height).
std::string PatternSizeText(int rows, int cols);

// A planar calibration target. Pattern frame: origin at point (row 0, col 0), x along a row (increasing col),
// y across rows (increasing row), the target in its z = 0 plane. Points are numbered row-major
// (index = row·cols + col), the order OpenCV's detectors return for PatternSize().
struct CalibrationPattern {
  PatternKind kind = PatternKind::kAsymmetricCircles;
  // Asymmetric circles: rows of circles (OpenCV patternSize.height, 11 for OpenCV's acircles_pattern.png) and
  // circles per row (patternSize.width, 4). Chessboard: rows and columns of inner corners. Both in [2, 1000].
  int rows = 0;
  int cols = 0;
  // Metres. Asymmetric circles: OpenCV's squareSize, i.e. half the distance between neighbouring centres in a
  // row and the distance between consecutive rows; the nearest centres are √2·spacing_m apart.
  // Chessboard: square side.
  double spacing_m = 0.0;
  // Metres. Asymmetric circles: circle diameter, in (0, √2·spacing_m). Chessboard: 0.
  double circle_diameter_m = 0.0;

  int NumPoints() const { return rows * cols; }
  // cv::Size(cols, rows): the patternSize argument of cv::findCirclesGrid / cv::findChessboardCorners.
  cv::Size PatternSize() const { return cv::Size(cols, rows); }
  // The points in the pattern frame (metres), row-major, as OpenCV's samples/cpp/calibration.cpp builds them:
  //   asymmetric circles: p(i, j) = ((2·j + i mod 2)·spacing_m, i·spacing_m, 0)
  //   chessboard:         p(i, j) = (j·spacing_m, i·spacing_m, 0)
  std::vector<Eigen::Vector3d> ObjectPoints() const;
  // The printed face of the pattern faces −z of the pattern frame, as in OpenCV: a camera sees the pattern
  // from the z < 0 half-space, with the pattern's z axis pointing away from it (into the board). Seen from the
  // other side the grid is mirrored, and a detector would number its points differently.
  static Eigen::Vector3d PrintedFaceNormal() { return -Eigen::Vector3d::UnitZ(); }
  // T_world_pattern of the floor reference view, which defines the world frame (DESIGN §3): the pattern lies
  // printed face up on the floor, so world = pattern rotated by π about its x axis: world x = pattern x,
  // world y = −pattern y, world z (up) = −pattern z, origin at object point 0.
  static Rigid3d FloorViewPose() {
    return Rigid3d(Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  }
};

// A class of rig markers an edge detector tells apart by colour: a box in HSV. HSV is computed from the
// camera's output RGB (gamma-encoded, as delivered) like OpenCV's cvtColor(COLOR_RGB2HSV_FULL), with hue as an
// angle in [0, 2π) and saturation, value in [0, 1]. A pixel is in the class when its hue lies in the half-open
// range [hue_min_rad, hue_max_rad) — wrapping through 0 when hue_min_rad > hue_max_rad (red: 340°…20°) — and
// its saturation ≥ min_saturation and value ≥ min_value. Hue ranges of different classes may touch, never
// overlap, so a pixel belongs to at most one class.
struct MarkerColorClass {
  std::string name;
  double hue_min_rad = 0.0;  // [0, 2π)
  double hue_max_rad = 0.0;  // [0, 2π), ≠ hue_min_rad
  double min_saturation = 0.5;
  double min_value = 0.25;
  // The marker's colour in linear RGB, each in [0, 1], for the simulator and displays; not used to detect.
  std::optional<Eigen::Vector3d> rgb_linear;

  // Whether hue (radians, any value; taken modulo 2π) lies in the hue range.
  bool HueInRange(double hue_rad) const;
  // Whether an HSV pixel (hue in radians, saturation and value in [0, 1]) belongs to the class.
  bool Contains(double hue_rad, double saturation, double value) const;
};

// One coloured sphere on the rig.
struct RigMarker {
  std::string id;                                            // unique in the rig; same characters as a camera id
  std::string color_class;                                   // MarkerColorClass::name
  Eigen::Vector3d position_rig_m = Eigen::Vector3d::Zero();  // centre, rig frame, metres
  double diameter_m = 0.0;                                   // > 0
};

// Standard deviations of a pose, isotropic: rotation angle (radians) and translation (metres).
struct PoseSigma {
  double rotation_rad = 0.0;   // > 0
  double translation_m = 0.0;  // > 0
};

// The rig of coloured markers that carries the probe camera. The rig frame is fixed to the rig and defined by
// the marker positions. At least 3 markers, not all within 1 mm of one line; markers do not overlap.
struct Rig {
  std::vector<MarkerColorClass> color_classes;
  std::vector<RigMarker> markers;
  // Maps probe-camera coordinates to rig coordinates (hand-eye result, DESIGN §2.2); nullopt = not yet
  // calibrated. Probe pose: T_world_cam = T_world_rig · T_rig_cam.
  std::optional<Rigid3d> T_rig_cam;
  // Uncertainty of T_rig_cam; only with T_rig_cam.
  std::optional<PoseSigma> T_rig_cam_sigma;

  const MarkerColorClass* FindColorClass(std::string_view name) const;  // nullptr when absent
};

// The whole studio description (studio.yaml).
struct Studio {
  static constexpr int kFormatVersion = 1;  // "lightcap.studio/1"

  int version = kFormatVersion;
  std::string name;
  std::vector<StudioCamera> cameras;  // at least one; at most one principal, at most one probe
  CalibrationPattern pattern;
  std::optional<Rig> rig;  // needs exactly one probe camera
  // α of the probe lens's radiometric fall-off C(θ) = α·θ² + 1, θ in radians (DESIGN §2.4); in 1/rad².
  // nullopt = not yet measured. Only with a probe camera.
  std::optional<double> radiometric_alpha;

  const StudioCamera* FindCamera(std::string_view id) const;                // nullptr when absent
  std::vector<const StudioCamera*> CamerasWithRole(CameraRole role) const;  // in file order
};

// A problem in a Studio: `field` is the dotted path of the offending field in studio.yaml's keys
// ("cameras[3].id", "rig.markers[2].color_class"), `problem` says what is wrong in one line.
struct StudioProblem {
  std::string field;
  std::string problem;
};

// The first problem of `studio` (in file order), or nullopt when it is valid: every rule stated in this header
// and in docs/formats.md. LoadStudio/ParseStudio run it and add the file and line.
std::optional<StudioProblem> FindStudioProblem(const Studio& studio);

// Checks a pose against the invariant at the top of this file; on failure sets *why (when not null).
bool IsValidPose(const Rigid3d& pose, std::string* why);

// Whether `key` is a Z85-encoded 32-byte CurveZMQ key: 40 characters of the Z85 alphabet.
bool IsZ85Key(std::string_view key);

}  // namespace lightcap
