// Probe registration (DESIGN §2.2, docs/registration.md "Method"): the rig's coloured markers seen by the fixed,
// calibrated witness cameras give the rig pose T_world_rig of one probe capture, with its covariance.
//
//   const std::vector<WitnessCamera> cams = LoadWitnessCameras(paths.OutDir() / "calibration.yaml", studio);
//   const MarkerLog log(paths, cams);                          // reads the session log once
//   for (const session::ProbeCapture& c : captures.captures) {
//     const RigPoseEstimate e = EstimateRigPose(*studio.rig, cams, log.Window(c.capture_timestamp_ns, 0.5), {});
//     if (!e.ok) std::cerr << "probe " << c.probe_index << ": " << e.problem << "\n";
//   }
//
// Frames and conventions (DESIGN §3): T_a_b maps frame b to frame a; metres and radians; pixels in OpenCV's
// convention. Pose uncertainty is in the tangent space of calibration.yaml's pose_sigma: R_true = R̂·Exp(ω) with ω in
// the pose's *source* frame (camera frame for T_world_cam, rig frame for T_world_rig), t_true = t̂ + υ in the world.
// No output holds a NaN: an estimate that cannot be made is `ok = false` with a one-line `problem`.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/session/session_folder.h"
#include "common/studio/studio.h"

namespace lightcap::reg {

// One calibrated, fixed witness camera.
struct WitnessCamera {
  std::string id;               // studio.yaml camera id
  std::string unit_id;          // the edge unit that streams it (studio.yaml); the log's UnitHello may rename
  CameraIntrinsics intrinsics;  // complete (calibrated)
  Rigid3d T_world_cam;          // camera → world
  // σ of the pose as calibration.yaml's pose_sigma: (ωx ωy ωz) rad in the camera frame, (υx υy υz) m in the world;
  // zeros = not known (no propagation).
  Eigen::Matrix<double, 6, 1> pose_sigma = Eigen::Matrix<double, 6, 1>::Zero();
  // σ of intrinsics.params in the model's order; empty = not known (no propagation).
  std::vector<double> intrinsics_sigma;
  // The joint covariance with the witnesses of the same vector (calibration.yaml `joint_covariance`): entry j is
  // Σ(this camera's [pose tangent (6), intrinsics], camera j's), (6+N)×(6+N_j). Empty = the σs above only,
  // independent of the other cameras.
  std::vector<Eigen::MatrixXd> covariance_with;
};

// Σ_c Σ_d G[c]·Σ_cd·G[d]ᵀ: the first-order covariance an estimate receives from the witnesses' own uncertainty, G[c]
// (m × (6+N_c), columns [pose tangent, intrinsics]) its sensitivity to camera c's parameters (empty = none). Σ_cd from
// covariance_with where every camera has it, else the σs taken as independent (Σ_cd = 0 for c ≠ d).
Eigen::MatrixXd PropagateWitnessCovariance(const std::vector<WitnessCamera>& cams,
                                           const std::vector<Eigen::MatrixXd>& G);

// One 2-D marker centroid in one witness frame.
struct MarkerObservation {
  int camera = -1;          // index into the WitnessCamera vector
  std::string color_class;  // MarkerColorClass::name
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  double sigma_px = 0.3;             // centroid σ (the unit's, else RegistrationOptions::default_sigma_px), > 0
  int64_t capture_timestamp_ns = 0;  // the unit's clock
  uint64_t frame_index = 0;          // the unit's frame index (frames of one camera are told apart by it)
};

struct RegistrationOptions {
  // Capture window w (seconds): witness frames in [t − w/2, t + w/2] belong to the capture at t.
  double window_s = 1.0;
  // Largest rig motion over the window (metres) before the capture fails.
  double max_motion_m = 1e-3;
  // Detections whose reprojection misses the registered marker by more than this many σ are rejected.
  double outlier_sigma = 5.0;
  // σ of a centroid whose unit does not state one (pixels).
  double default_sigma_px = 0.3;
  // Read every observation as its marker sphere's silhouette centroid (docs/registration.md "Sphere model"); false:
  // as the projection of the sphere's centre (what registration assumed before; kept to measure the model).
  bool sphere_model = true;
  // True when every field is finite and positive; else *why (if not null) names the field.
  bool Check(std::string* why) const;
};

// A detection used for the estimate and the rig marker it was assigned to.
struct AssignedObservation {
  int observation = -1;  // index into the input observations
  int marker = -1;       // index into rig.markers
};

// The rig pose of one probe capture.
struct RigPoseEstimate {
  bool ok = false;
  std::string problem;  // one line when !ok, e.g. "rig seen by fewer than two cameras (w3)"
  Rigid3d T_world_rig;  // rig → world
  // 6×6 covariance of (ω, υ): R_true = R̂·Exp(ω) (ω in the rig frame, rad), t_true = t̂ + υ (world, m). Includes the
  // propagated witness pose/intrinsics σ. Zero when !ok.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  double rms_px = 0;    // RMS of the used observations' reprojection errors (pixels)
  double motion_m = 0;  // rig motion over the window: largest per-camera centroid drift scaled to metres
  std::vector<AssignedObservation> used;
  // Per entry of `used`: reprojection error at T_world_rig, predicted silhouette centroid − observed (pixels).
  std::vector<Eigen::Vector2d> residual_px;
  // Per entry of `used`: the sphere model's offset δ = silhouette centroid − projected centre at T_world_rig
  // (host/register/sphere_centroid.h), pixels; observed − δ is what the centre's projection was fitted to.
  std::vector<Eigen::Vector2d> sphere_offset_px;
  std::vector<std::pair<int, std::string>> rejected;  // (input observation, reason: "ghost", "outlier 7.1σ", ...)
  // Per rig marker: its triangulated world position (metres) and whether it was found. Unfound markers hold
  // T_world_rig · position_rig (never NaN).
  std::vector<Eigen::Vector3d> marker_world;
  std::vector<bool> marker_found;
  std::vector<int> cameras;  // witness cameras that took part (indices), ascending
  int frames = 0;            // witness frames that took part
};

// Witness cameras of calibration.yaml that the studio lists as witnesses (studio order). InputError naming the file
// when it cannot be read or holds no witness camera of the studio.
std::vector<WitnessCamera> LoadWitnessCameras(const std::filesystem::path& calibration_yaml, const Studio& studio);

// Every marker observation of every witness unit in the session log, sorted by capture time: the log is read once
// (unit → camera by its UnitHello, else studio.yaml's unit_id) and windows are cut from memory.
class MarkerLog {
 public:
  MarkerLog() = default;
  // InputError when the log cannot be read. default_sigma_px replaces a unit's sigma_px of 0.
  MarkerLog(const session::SessionPaths& paths, const std::vector<WitnessCamera>& cameras,
            double default_sigma_px = 0.3);
  // From observations already in memory (tests, benches); sorted here.
  explicit MarkerLog(std::vector<MarkerObservation> observations);

  // Observations with capture time in [begin_ns, end_ns].
  std::vector<MarkerObservation> Window(int64_t begin_ns, int64_t end_ns) const;
  // Observations in [t − window_s/2, t + window_s/2].
  std::vector<MarkerObservation> Window(int64_t center_ns, double window_s) const;
  const std::vector<MarkerObservation>& all() const { return observations_; }

 private:
  std::vector<MarkerObservation> observations_;  // by capture time
};

// The same as MarkerLog(paths, cameras).Window(begin_ns, end_ns), for one window.
std::vector<MarkerObservation> ReadMarkerObservations(const session::SessionPaths& paths,
                                                      const std::vector<WitnessCamera>& cameras, int64_t begin_ns,
                                                      int64_t end_ns);

// The rig pose from the observations of one capture window (docs/registration.md "Method", steps 1–7), each
// observation read as the silhouette centroid of its marker's sphere (the rig's diameter_m; "Sphere model": the
// pose is estimated on the centres' projections, then twice more with the observations corrected by the sphere's
// offset at the previous pose). Never throws for bad data: failures are `ok = false` with the problem. Options that
// fail Check give a failed estimate.
RigPoseEstimate EstimateRigPose(const Rig& rig, const std::vector<WitnessCamera>& cams,
                                const std::vector<MarkerObservation>& obs, const RegistrationOptions& options);

// Step 7: T_world_cam = T_world_rig · T_rig_cam and its covariance (tangent as above, ω in the camera frame), from
// the rig pose's covariance and T_rig_cam's own (ω in the camera frame, υ in the rig frame), independent.
void ComposeProbePose(const Rigid3d& T_world_rig, const Eigen::Matrix<double, 6, 6>& cov_world_rig,
                      const Rigid3d& T_rig_cam, const Eigen::Matrix<double, 6, 6>& cov_rig_cam, Rigid3d* T_world_cam,
                      Eigen::Matrix<double, 6, 6>* cov_world_cam);

}  // namespace lightcap::reg
