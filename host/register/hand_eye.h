// Hand-eye calibration of T_rig_cam (DESIGN §2.2, docs/registration.md "Hand-eye calibration of T_rig_cam"): the
// standing pattern seen by the witnesses and by the probe camera from several rig stations gives the probe camera's
// pose on its rig, with its covariance.
//
//   const session::SessionPaths paths(dir);
//   const Studio studio = session::ReadSessionStudio(paths);
//   const std::vector<reg::WitnessCamera> cams = reg::LoadWitnessCameras(paths.OutDir() / "calibration.yaml", studio);
//   const HandEyeInput input = ReadHandEyeInput(paths, studio, cams, {});   // InputError: phase missing, ...
//   const HandEyeResult r = SolveHandEye(input, {});                          // InputError: no usable station, ...
//   WriteHandEyeFile(r, paths.OutDir() / "hand_eye.yaml");
//
// One joint least-squares problem (Ceres), witness cameras and probe intrinsics fixed: unknowns T_rig_cam,
// T_world_pattern and every usable station's T_world_rig; whitened residuals (σ units) of every assigned witness
// marker observation of each station (EstimateRigPose's assignment), of the probe's pattern points
// (Kannala–Brandt through T_world_rig,s · T_rig_cam), and of the witnesses' pattern points of the phase; Huber loss.
// Frames (DESIGN §3): T_a_b maps b to a; metres, radians, OpenCV pixels. Tangent of T_rig_cam as hand_eye.yaml's
// pose_sigma: R_true = R̂·Exp(ω), ω in the probe camera frame; t_true = t̂ + υ in the rig frame.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/pattern/pattern_detector.h"
#include "common/session/session_folder.h"
#include "common/studio/studio.h"
#include "host/calib/session_input.h"
#include "host/register/rig_registration.h"

namespace lightcap::host {

inline constexpr const char* kHandEyeOutputFormat = "lightcap.hand_eye/1";

struct HandEyeOptions {
  // Marker frames in [t − window_s/2, t + window_s/2] belong to the station captured at t (seconds).
  double window_s = 1.0;
  // σ of a marker centroid / pattern point whose detection does not state one (pixels). The pattern's is the
  // calibration's (calib::SessionInputOptions::default_sigma_px), which is also what the probe's image detections
  // (handeye/capture_NNNN.png) get.
  double default_marker_sigma_px = 0.3;
  double default_pattern_sigma_px = calib::SessionInputOptions{}.default_sigma_px;
  // Detection of the pattern in the probe's images (images level).
  PatternDetectorOptions detector;
  // Circle grids: correct each detected centre by the offset between a circle's image centroid (what a detector
  // finds) and the image of its centre, predicted through the probe's Kannala–Brandt model at the board pose the
  // points give (docs/registration.md "Hand-eye accuracy": without it the fisheye views bias T_rig_cam).
  bool correct_circle_centroids = true;
  // Huber loss scale in σ units: residuals up to this many σ count quadratically.
  double huber_sigma = 3.0;
  // Propagate the witness cameras' pose_sigma / intrinsics_sigma into T_rig_cam's covariance (first order).
  bool propagate_witness_sigma = true;
  // Fewest probe pattern points for a station to take part (a fisheye PnP of a planar board needs 4).
  int min_probe_points = 6;
  // True when every value is finite and in range; else *why (if not null) names the field.
  bool Check(std::string* why) const;
};

// The standing pattern as one witness camera saw it over the phase: the mean of its complete detections.
struct WitnessPatternView {
  int camera = -1;                     // index into HandEyeInput::witnesses
  std::vector<Eigen::Vector2d> uv_px;  // object-point order, mean over `frames`
  double sigma_px = 0.0;               // σ of each mean coordinate: the detections' σ / √frames
  int frames = 0;
};

struct HandEyeStationInput {
  int index = 0;                                // handeye/captures.yaml station index
  int64_t capture_timestamp_ns = 0;             // host clock
  std::vector<reg::MarkerObservation> markers;  // the station's window
  std::vector<Eigen::Vector2d> probe_px;        // the probe's pattern points
  std::vector<int> point_ids;                   // object point of each
  double probe_sigma_px = 0.0;
  // Images level: the image detected (relative to the session folder), and why the pattern was not found there
  // (one line naming the station and the file; empty when found or at features level).
  std::string image_file;
  PatternDetectionMethod method = PatternDetectionMethod::kNone;  // how the board was found
  std::string problem;
};

struct HandEyeInput {
  Rig rig;
  CalibrationPattern pattern;
  std::string probe_id;
  CameraIntrinsics probe_intrinsics;  // kannala_brandt, params set
  std::vector<reg::WitnessCamera> witnesses;
  std::vector<WitnessPatternView> witness_pattern;  // cameras that saw the whole pattern in the phase
  std::vector<HandEyeStationInput> stations;
};

// Reads the hand-eye phase of a session (docs/registration.md "Hand-eye session data"): PHASE_HAND_EYE records and
// the witnesses' pattern detections between them, handeye/captures.yaml, the probe's pattern points
// (handeye/pattern_points.yaml when present, else the pattern detected with common/pattern in every station's
// handeye/capture_NNNN.png, σ default_pattern_sigma_px), each station's marker window. A station whose image is
// missing or shows no pattern keeps no points and says why in HandEyeStationInput::problem. InputError (one line,
// naming the file) when the phase is missing, the station list is missing or empty, the studio has no rig or probe
// camera, neither the points file nor any station image exists, an image cannot be read, or no witness camera saw
// the whole pattern.
HandEyeInput ReadHandEyeInput(const session::SessionPaths& paths, const Studio& studio,
                              const std::vector<reg::WitnessCamera>& witnesses, const HandEyeOptions& options);

struct HandEyeStationResult {
  int index = 0;
  bool used = false;
  std::string problem;  // one line when !used: "station 3: rig seen by fewer than two cameras (w3)"
  Rigid3d T_world_rig;  // refined (used) or EstimateRigPose's (when it succeeded)
  int probe_points = 0;
  int markers = 0;       // rig markers assigned
  int observations = 0;  // marker observations used
  double rms_px = 0.0;   // probe pattern reprojection RMS at the solution (pixels)
};

struct HandEyeResult {
  Rigid3d T_rig_cam;
  // 6×6 covariance of (ω, υ) above: the problem's (ceres::Covariance) plus, with propagate_witness_sigma, the witness
  // cameras' propagated. Its square-rooted diagonal is pose_sigma.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 6> covariance_problem = Eigen::Matrix<double, 6, 6>::Zero();  // without the witnesses'
  Rigid3d T_world_pattern;
  std::vector<HandEyeStationResult> stations;  // every input station
  int usable_stations = 0;
  double rms_probe_px = 0.0;  // RMS per coordinate at the solution, pixels
  double rms_witness_markers_px = 0.0;
  double rms_witness_pattern_px = 0.0;  // of the mean detections
  double final_cost = 0.0;              // ½ Σ robustified whitened residuals²
  int residuals = 0;                    // scalar residuals
  int iterations = 0;
  Eigen::Matrix<double, 6, 1> PoseSigma() const;
};

// Solves the problem of the header comment. InputError "no usable hand-eye station: station 0: ...; station 1: ..."
// when no station has both a registered rig and the probe's pattern points, "the pattern is not seen by the witness
// cameras" without witness pattern views, or when the solver fails. Per-station problems are in `stations`.
HandEyeResult SolveHandEye(const HandEyeInput& input, const HandEyeOptions& options);

// out/hand_eye.yaml (format lightcap.hand_eye/1, docs/registration.md), written atomically.
std::string HandEyeToYaml(const HandEyeResult& result);
void WriteHandEyeFile(const HandEyeResult& result, const std::filesystem::path& path);

}  // namespace lightcap::host
