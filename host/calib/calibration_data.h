// What a multi-camera calibration reads (cameras, pattern, 2-D observations per camera and view) and estimates.
//
// A *view* is one placement of the planar pattern: every camera that saw the pattern at that instant contributes one
// PatternObservation with the same view index (DESIGN §2.1). The pattern frame is CalibrationPattern's (studio.h):
// origin at point 0, x along a row, y across rows, the target in z = 0; object_points are in it, metres.
//
// World frame (DESIGN §3): when a view of the pattern lying on the floor is designated (world_reference), the world
// is that pattern frame turned so that Z points up (CalibrationPattern::FloorViewPose); otherwise the world is the first camera's
// frame. Every pose below is T_a_b, mapping frame-b coordinates to frame a.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"
#include "host/calib/calibration_model.h"

namespace lightcap::calib {

// A camera whose intrinsics and pose are to be estimated.
struct CameraToCalibrate {
  std::string id;  // for messages and outputs, e.g. "witness_3"
  CameraRole role = CameraRole::kWitness;
  // Pinhole + Brown–Conrady (witness, principal), its rational extension for wide-angle lenses, or Kannala–Brandt
  // for a fisheye lens.
  CalibrationModel model = PinholeBrownConrady{};
  int width = 0;   // pixels
  int height = 0;  // pixels
};

// One camera's detection of the pattern in one view. image_points[i] (pixels, OpenCV convention) is the image of
// object point point_ids[i]; a partial board simply lists fewer ids. sigma_px: standard deviation of each image
// coordinate (pixels), used to whiten the residuals.
struct PatternObservation {
  int camera = -1;  // index into CalibrationData::cameras
  int view = -1;    // index into CalibrationData::view_names
  std::vector<Eigen::Vector2d> image_points;
  std::vector<int> point_ids;
  double sigma_px = 0.5;
};

// The view whose pattern pose defines the world frame, and that pose.
struct WorldReference {
  int view = -1;
  Rigid3d T_world_pattern;
};

// Where the views came from a session's log: which views one camera took part in (view indices, ascending).
struct ViewCoverage {
  std::string camera_id;
  std::vector<int> seen;       // it detected the whole pattern
  std::vector<int> not_seen;   // it sent a frame without the pattern (out of its view, partly hidden)
  std::vector<int> no_frame;   // it sent no frame: its unit was not streaming then (late, restarting, down)
};

// A camera of the studio left out of the calibration, and why (one line).
struct LeftOutCamera {
  std::string camera_id, why;
};

struct CalibrationData {
  std::vector<CameraToCalibrate> cameras;
  std::vector<Eigen::Vector3d> object_points;  // pattern frame, metres
  std::vector<std::string> view_names;         // one per view, for messages ("frame_12", "left03.jpg")
  std::vector<PatternObservation> observations;
  std::optional<WorldReference> world_reference;
  // From a session log (host/calib/session_input.h): per camera, the views it saw, did not see, sent no frame for;
  // and the cameras left out. Reported in the summary; the estimation does not read them.
  std::vector<ViewCoverage> coverage;
  std::vector<LeftOutCamera> left_out;

  int NumCameras() const { return static_cast<int>(cameras.size()); }
  int NumViews() const { return static_cast<int>(view_names.size()); }
};

// The first problem of `data` in one line, or an empty string: at least one camera; every camera with a unique
// non-empty id, a size ≥ 1 px; object points finite, at least 4; each observation with a camera and view in range,
// as many image points as ids, ids in range and not repeated, finite coordinates, sigma_px finite and > 0; at most
// one observation per camera and view; a world reference view in range and seen by some camera.
std::string FindDataProblem(const CalibrationData& data);

// The estimate: per camera its intrinsics (the model's parameters in its order) and T_world_cam; per view
// T_world_pattern, nullopt for a view that is not estimated (seen by no usable camera).
struct CalibrationEstimate {
  std::vector<std::vector<double>> intrinsics;
  std::vector<Rigid3d> T_world_cam;
  std::vector<std::optional<Rigid3d>> T_world_pattern;
};

// "camera 'cam_3'" / "view 'frame_12'": for messages.
std::string CameraName(const CalibrationData& data, int camera);
std::string ViewName(const CalibrationData& data, int view);

}  // namespace lightcap::calib
