// The stages of EstimateRigPose (docs/registration.md "Method"), internal to host/register: association (steps 1–4,
// rig_association.cc), triangulation (step 5, rig_triangulation.cc), rig pose and covariance (step 6,
// rig_pose.cc) and the motion checks (step 3's window and per-frame tests, rig_checks.cc). rig_registration.cc
// runs them in that order; the sphere model's passes (step 7) keep the first association and repeat step 5 on.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "host/register/rig_registration.h"
#include "host/register/still_window.h"
#include "host/solve/pose_manifold.h"

namespace lightcap::reg {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Markers closer than this to one line leave the roll about it unobservable (docs/formats.md "Rig": 1 mm).
inline constexpr double kCollinear_m = 1e-3;

// A length for messages, e.g. Length(0.0142, "mm") = "14.2 mm" (units "mm" or "cm").
std::string Length(double m, const char* unit);

// The pre-computed per-camera data of one EstimateRigPose call.
struct CameraBlocks {
  std::vector<solve::PoseBlock> pose;
  std::vector<Eigen::Vector3d> centre;
};

// One usable observation (a finite centroid of a colour on the rig).
struct Prep {
  int obs = -1;
  int cam = -1;
  int cls = -1;
  int track = -1;
  bool rejected = false;
};

// The detections of one colour in consecutive frames of one camera.
struct Track {
  int cam = -1;
  int cls = -1;
  std::vector<int> preps;
  Eigen::Vector2d last_uv = Eigen::Vector2d::Zero();
  uint64_t last_frame = 0;
  Eigen::Vector3d dir = Eigen::Vector3d::UnitZ();  // world ray of the track's mean centroid, unit
  bool steady = false;
  bool valid = true;  // its mean centroid is in the camera model's domain
};

// Steps 1–4: which observation is which marker. `problem` is empty when at least 3 markers were assigned.
struct Association {
  std::vector<Prep> preps;
  std::vector<Track> tracks;
  std::vector<std::vector<int>> preps_of_marker;  // per rig marker: its preps (not rejected)
  std::vector<std::pair<int, std::string>> rejected;
  bool had_unsteady = false;
  bool camera_problem = false;  // failed for too few cameras: no point in a per-frame retry
  std::string problem;
};

// Associates the observations obs[subset] (in time order) with the rig's markers.
Association Associate(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                      const std::vector<MarkerObservation>& obs, const std::vector<int>& subset);

// Every valid track's ray again, through its mean centroid in `obs` (the same observations moved by a sub-pixel
// sphere offset, the association unchanged); a track whose moved centroid does not unproject keeps its ray.
void RefreshTrackRays(const std::vector<WitnessCamera>& cams, const std::vector<MarkerObservation>& obs,
                      Association* a);

// Step 5: every assigned marker triangulated (e->marker_world, marker_found), its outliers rejected (in `a` and
// e->rejected). Returns the problem when fewer than 3 non-collinear markers are found, else "".
std::string TriangulateMarkers(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                               const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                               Association* a, RigPoseEstimate* e);

// Step 6's linearisation at the solution, for the motion check.
struct PoseSolution {
  Mat6 measurement_covariance = Mat6::Zero();                 // H⁻¹, without the witnesses' propagated covariance
  std::map<std::pair<int, int>, MarkerLinearisation> groups;  // per (camera, marker)
};

// Step 6: Kabsch on the triangulated markers, the rig pose on every assigned observation, its covariance. Fills
// *e (ok, pose, covariance, used, residuals, cameras, frames); returns the problem, else "".
std::string SolveRigPose(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                         const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                         const Association& a, RigPoseEstimate* e, PoseSolution* solution);

// Everything of one estimate, plus the measurement-only covariance for motion tests.
struct CoreResult {
  RigPoseEstimate estimate;
  Mat6 measurement_covariance = Mat6::Zero();
  bool had_unsteady = false;
  bool camera_problem = false;
};

// The one-line problem of a capture whose rig moved by motion_m over the window.
std::string MovedProblem(double motion_m, const RegistrationOptions& options);

// The window's motion: the pose on its first half of frames against its second half (e->motion_m). True when the
// rig moved significantly by more than the limit.
bool MovedOverWindow(const Rig& rig, const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                     const PoseSolution& solution, RigPoseEstimate* e);

// The per-frame check of a window with unsteady tracks or that failed: `core` registers each frame (the
// observations within a few ms of its first) on its own; a frame significantly off the window's pose (else the
// first usable frame's) by more than the limit is a moving rig. Returns the largest such motion, or a negative
// number when the rig did not move.
double MovedBetweenFrames(const Rig& rig, const std::vector<MarkerObservation>& obs, const std::vector<int>& order,
                          const RegistrationOptions& options, const CoreResult& window,
                          const std::function<CoreResult(const std::vector<int>&)>& core);

}  // namespace lightcap::reg
