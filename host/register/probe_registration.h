// Registration of every probe capture of a session (docs/registration.md): rig pose per capture, the probe camera's
// pose T_world_cam = T_world_rig · T_rig_cam with its covariance, out/probe_poses.yaml and the report PNGs.
//
//   const Studio studio = session::ReadSessionStudio(paths);
//   const auto cams = LoadWitnessCameras(paths.OutDir() / "calibration.yaml", studio);
//   const RigCamPrior rig_cam = ResolveRigCam(paths, studio, std::nullopt);
//   const ProbeRegistration run = RegisterProbes(*studio.rig, cams, MarkerLog(paths, cams),
//                                                session::ReadProbeCaptures(paths.CapturesYaml()), rig_cam, {});
//   WriteRegistrationOutputs(run, *studio.rig, cams, rig_cam, "out/calibration.yaml", paths.OutDir());
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/session/probe_files.h"
#include "host/register/rig_registration.h"

namespace lightcap::reg {

inline constexpr const char* kProbePosesFile = "probe_poses.yaml";
inline constexpr const char* kProbePosesFormat = "lightcap.probe_poses/1";
inline constexpr const char* kHandEyeFile = "hand_eye.yaml";
inline constexpr const char* kHandEyeFormat = "lightcap.hand_eye/1";
inline constexpr const char* kRegistrationReportDir = "registration_report";

// T_rig_cam and its covariance: tangent (ω rad in the probe camera frame, υ m in the rig frame), as hand_eye.yaml's
// pose_sigma.
struct RigCamPrior {
  Rigid3d T_rig_cam;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::string source;  // "hand_eye" | "studio"
};

// T_rig_cam and pose_sigma (and covariance, when present) of a hand_eye.yaml (lightcap.hand_eye/1); the other
// fields are not needed here and are not checked. InputError "file:line: field: problem".
RigCamPrior ReadHandEyeFile(const std::filesystem::path& path);

// `hand_eye` when given, else SESSION/out/hand_eye.yaml when it exists, else studio.yaml's rig.T_rig_cam with
// rig.T_rig_cam_sigma (per-axis σs; zero when absent). InputError "rig.T_rig_cam is not calibrated: run lightcap
// handeye SESSION first" when none exists.
RigCamPrior ResolveRigCam(const session::SessionPaths& paths, const Studio& studio,
                          const std::optional<std::filesystem::path>& hand_eye);

// The witness cameras of a session for the CLI steps (register, handeye): `calibration` when given, else
// SESSION/out/calibration.yaml; *used (if not null) receives the path read. InputError "PATH: no calibration (run
// lightcap calibrate SESSION first, or pass --calibration FILE)" when the file does not exist.
std::vector<WitnessCamera> LoadSessionWitnesses(const session::SessionPaths& paths, const Studio& studio,
                                                const std::optional<std::filesystem::path>& calibration,
                                                std::filesystem::path* used = nullptr);

// One probe capture's outcome.
struct ProbePose {
  int index = 0;
  int64_t capture_timestamp_ns = 0;
  RigPoseEstimate rig;                          // rig.ok: registered
  std::vector<MarkerObservation> observations;  // of the capture's window (what rig.used/rejected index)
  Rigid3d T_world_cam;                          // only when rig.ok
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  // of T_world_cam (ω camera frame)
};

struct ProbeRegistration {
  std::vector<ProbePose> probes;  // captures.yaml order
  int num_registered = 0;
  int num_failed = 0;
};

// Registers every capture (a failed one never stops the others). progress(done, total) after each.
ProbeRegistration RegisterProbes(const Rig& rig, const std::vector<WitnessCamera>& cams, const MarkerLog& log,
                                 const session::ProbeCaptures& captures, const RigCamPrior& rig_cam,
                                 const RegistrationOptions& options,
                                 const std::function<void(int, int)>& progress = {});

// probe_poses.yaml's text (docs/registration.md "Outputs"). `calibration` is written as given (relative to the
// session folder).
std::string ProbePosesYaml(const ProbeRegistration& run, const Rig& rig, const std::vector<WitnessCamera>& cams,
                           const RigCamPrior& rig_cam, const std::string& calibration);

// <dir>/probe_poses.yaml and <dir>/registration_report/{positions,residuals}.png. Returns the paths written relative
// to `dir`. InputError naming the file when one cannot be written.
std::vector<std::string> WriteRegistrationOutputs(const ProbeRegistration& run, const Rig& rig,
                                                  const std::vector<WitnessCamera>& cams, const RigCamPrior& rig_cam,
                                                  const std::string& calibration, const std::filesystem::path& dir);

}  // namespace lightcap::reg
