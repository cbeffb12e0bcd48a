// Calibrate: checks, per-camera initialisation, pose initialisation, the final bundle adjustment, file output.
#include "host/calib/calibrator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/base/log.h"
#include "host/solve/pose_conversion.h"

namespace lightcap::calib {
namespace {

LogCategory kLog("calib");

// Usability bounds of CalibrationResult::usable: residuals 10× the stated σ, or 5 % of the points rejected (a
// sound detector loses well under 1 %).
constexpr double kMaxVarianceFactor = 100.0;
constexpr double kMaxRejectedFraction = 0.05;
// The relative rotation of two cameras estimated from different views agrees to ~0.1° with good detections; 2°
// means some views contradict the others.
constexpr double kMaxEdgeSpreadRad = 2.0 * 3.14159265358979 / 180.0;

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// The floor view places the world: its board lay on the floor, z = 0. Had another view been taken for it (the floor
// view not recorded: a calibration phase begun after the board lay down, so that the next view became view 0), the
// boards of other views and cameras come out below the floor, which no board can be and a camera rarely is. One
// note says so; the calibration itself is not changed. The margin is far above the calibration's errors (mm).
constexpr double kBelowFloorM = 0.05;
void CheckFloorIsTheFloor(const CalibrationData& data, const CalibrationEstimate& est,
                          std::vector<std::string>* notes) {
  if (!data.world_reference) return;
  int views = 0, views_below = 0;
  double lowest = 0.0;
  for (const std::optional<Rigid3d>& T : est.T_world_pattern) {
    if (!T) continue;
    ++views;
    double low = 0.0;
    for (const Eigen::Vector3d& p : data.object_points) low = std::min(low, (*T * p).z());
    lowest = std::min(lowest, low);
    views_below += low < -kBelowFloorM ? 1 : 0;
  }
  std::string cameras;
  for (int c = 0; c < data.NumCameras(); ++c) {
    if (est.T_world_cam[c].translation.z() < -kBelowFloorM)
      cameras += (cameras.empty() ? "" : ", ") + data.cameras[c].id;
  }
  if (views_below == 0 && cameras.empty()) return;
  notes->push_back("the world looks misplaced: " + std::to_string(views_below) + " of " + std::to_string(views) +
                   " views put the board below the floor (lowest z = " + Fixed(lowest, 2) + " m)" +
                   (cameras.empty() ? "" : " and cameras " + cameras + " are below it") + ": was " +
                   ViewName(data, data.world_reference->view) +
                   " the board lying on the floor? If the floor view was not recorded, choose the view that was with "
                   "--floor-view, or calibrate with --no-floor-view");
}

bool AllFinite(const CalibrationEstimate& e) {
  for (const auto& K : e.intrinsics) {
    for (double v : K) {
      if (!std::isfinite(v)) return false;
    }
  }
  for (const Rigid3d& T : e.T_world_cam) {
    if (!T.rotation.coeffs().allFinite() || !T.translation.allFinite()) return false;
  }
  for (const auto& T : e.T_world_pattern) {
    if (T && (!T->rotation.coeffs().allFinite() || !T->translation.allFinite())) return false;
  }
  return true;
}

// Per-camera procedure (joint_intrinsics false): the final adjustment held each camera's intrinsics at its own
// single-camera calibration, so its covariance has zero intrinsics blocks. The intrinsics' covariance is the one of
// that single-camera adjustment (cross terms between cameras are zero: each camera's were estimated from its own
// views; the poses' σ stay conditional on the intrinsics, docs/calibration.md). A camera whose single-camera
// covariance failed gets no σ and a note: a σ is never written as 0.
void UsePerCameraIntrinsicsCovariance(const CalibrationData& data, const std::vector<IntrinsicsInitResult>& init,
                                      BundleAdjustmentSummary* s, std::vector<std::string>* notes) {
  int row = 0;
  for (int c = 0; c < data.NumCameras(); ++c) {
    const BundleAdjustmentSummary& single = init[c].summary;
    const int n = static_cast<int>(init[c].params.size());
    row += 6;
    if (single.covariance_ok && !single.intrinsics_covariance.empty() && single.intrinsics_covariance[0].rows() == n) {
      s->intrinsics_covariance[c] = single.intrinsics_covariance[0];
      if (s->joint_covariance.rows() >= row + n) s->joint_covariance.block(row, row, n, n) = single.intrinsics_covariance[0];
    } else {
      s->intrinsics_covariance[c] = Eigen::MatrixXd();
      notes->push_back(CameraName(data, c) + ": intrinsics σ unavailable: its single-camera covariance failed (" +
                       single.covariance_message + ")");
    }
    row += n;
  }
}

}  // namespace

bool CalibrationOptions::Check(std::string* why) const {
  return intrinsics_init.Check(why) && extrinsics_init.Check(why) && bundle_adjustment.Check(why);
}

CalibrationResult Calibrate(const CalibrationData& data, const CalibrationOptions& options) {
  const std::string problem = FindDataProblem(data);
  if (!problem.empty()) throw InputError("calibration input: " + problem);
  std::string why;
  if (!options.Check(&why)) throw InputError("calibration options: " + why);
  auto progress = [&](const std::string& line) {
    if (options.progress) {
      options.progress(line);
    } else {
      LC_LOG(kLog, Info) << line;
    }
  };
  const int nc = data.NumCameras();
  std::vector<int> num_obs(nc, 0);
  for (const PatternObservation& o : data.observations) {
    if (!o.point_ids.empty()) ++num_obs[o.camera];
  }
  for (int c = 0; c < nc; ++c) {
    if (num_obs[c] == 0) {
      throw InputError(CameraName(data, c) + " never sees the pattern (no observation): it cannot be calibrated; " +
                       "check its images or detections, or leave it out");
    }
  }

  CalibrationResult result;
  std::vector<CameraViews> views(nc);
  result.init.resize(nc);
  std::vector<IntrinsicsInitResult> init(nc);
  for (int c = 0; c < nc; ++c) {
    IntrinsicsInitOptions init_options = options.intrinsics_init;
    init_options.final_covariance = !options.joint_intrinsics && options.bundle_adjustment.compute_covariance;
    init[c] = InitializeIntrinsics(data, c, init_options);
    if (!init[c].ok) throw InputError(init[c].message);
    result.init[c] = {init[c].focal_source, init[c].initial_focal_px, init[c].rms_px,
                      static_cast<int>(init[c].views.size())};
    progress(CameraName(data, c) + ": initial focal " + Fixed(init[c].initial_focal_px, 1) + " px (" +
             init[c].focal_source + "), alone RMS " + Fixed(init[c].rms_px, 3) + " px over " +
             std::to_string(init[c].views.size()) + " views");
    views[c].views = init[c].views;
    views[c].T_cam_pattern = init[c].T_cam_pattern;
    for (int v : init[c].views) {
      for (const PatternObservation& o : data.observations) {
        if (o.camera == c && o.view == v) views[c].num_points.push_back(static_cast<int>(o.point_ids.size()));
      }
    }
  }

  CalibrationEstimate& est = result.estimate;
  if (nc == 1) {
    // The camera is the world unless a reference view says otherwise.
    Rigid3d T_world_cam = Rigid3d::Identity();
    if (data.world_reference) {
      for (std::size_t k = 0; k < views[0].views.size(); ++k) {
        if (views[0].views[k] == data.world_reference->view) {
          T_world_cam = data.world_reference->T_world_pattern * views[0].T_cam_pattern[k].Inverse();
        }
      }
    }
    est.T_world_cam = {T_world_cam};
    est.T_world_pattern.assign(data.NumViews(), std::nullopt);
    for (std::size_t k = 0; k < views[0].views.size(); ++k) {
      est.T_world_pattern[views[0].views[k]] = T_world_cam * views[0].T_cam_pattern[k];
    }
  } else {
    InitializeExtrinsics(data, views, options.extrinsics_init, &est, &result.extrinsics);
    for (int v : result.extrinsics.single_camera_views) {
      result.notes.push_back(ViewName(data, v) + " is seen by one camera only: it constrains that camera's " +
                             "intrinsics, not the poses between cameras");
    }
    progress("poses initialised along " + std::to_string(result.extrinsics.tree_edges.size()) + " camera links from " +
             CameraName(data, result.extrinsics.root_camera));
  }
  est.intrinsics.resize(nc);
  for (int c = 0; c < nc; ++c) est.intrinsics[c] = init[c].params;
  if (!AllFinite(est)) throw InputError("calibration: the initialisation produced a non-finite value");

  progress("bundle adjustment: " + std::to_string(nc) + " camera(s), " + std::to_string(data.NumViews()) + " views, " +
           std::to_string(data.observations.size()) + " observations");
  result.initial_estimate = est;
  BundleAdjustmentOptions final_options = options.bundle_adjustment;
  if (!options.joint_intrinsics) final_options.freedom.assign(nc, IntrinsicsFreedom{true, false, -1});
  result.summary = BundleAdjust(data, final_options, &est);
  if (!result.summary.success) throw InputError("calibration: " + result.summary.message);
  if (!AllFinite(est)) throw InputError("calibration: the bundle adjustment produced a non-finite value");
  if (!options.joint_intrinsics && result.summary.covariance_ok) {
    UsePerCameraIntrinsicsCovariance(data, init, &result.summary, &result.notes);
  }
  if (!result.summary.rejected.empty()) {
    result.notes.push_back(std::to_string(result.summary.rejected.size()) + " point(s) rejected as outliers (> " +
                           Fixed(options.bundle_adjustment.outlier_threshold_sigma, 1) + " σ)");
  }
  if (!result.summary.projection_failures.empty()) {
    result.notes.push_back(std::to_string(result.summary.projection_failures.size()) +
                           " point(s) could not be projected (outside the camera model's domain) and were not used");
  }
  CheckFloorIsTheFloor(data, est, &result.notes);
  if (options.bundle_adjustment.compute_covariance && !result.summary.covariance_ok) {
    result.notes.push_back(result.summary.covariance_message);
  }
  const BundleAdjustmentSummary& s = result.summary;
  const int points = s.num_residuals / 2 + static_cast<int>(s.rejected.size());
  if (s.variance_factor > kMaxVarianceFactor || s.rejected.size() > kMaxRejectedFraction * points) {
    // The camera that contradicts the others: most of its points rejected, else the largest RMS.
    std::vector<int> rejected(nc, 0);
    for (const RejectedPoint& p : s.rejected) ++rejected[p.camera];
    auto rejected_fraction = [&](int c) {
      return rejected[c] / std::max(1.0, static_cast<double>(rejected[c] + s.camera_num_points[c]));
    };
    const bool by_rejection = s.rejected.size() > kMaxRejectedFraction * points;
    int worst = 0;
    for (int c = 1; c < nc; ++c) {
      const bool worse =
          by_rejection ? rejected_fraction(c) > rejected_fraction(worst) : s.camera_rms_px[c] > s.camera_rms_px[worst];
      if (worse) worst = c;
    }
    result.usable = false;
    result.problem = "the calibration does not explain the detections: residuals " +
                     Fixed(std::sqrt(std::max(0.0, s.variance_factor)), 1) + "× the stated σ, " +
                     std::to_string(s.rejected.size()) + " of " + std::to_string(points) + " points rejected; worst " +
                     CameraName(data, worst) + " (" + std::to_string(rejected[worst]) + " points rejected, RMS " +
                     Fixed(s.camera_rms_px[worst], 2) +
                     " px): check that its detections order the points like the other cameras' and that the "
                     "pattern stood still in each view";
  }
  if (result.extrinsics.max_edge_rotation_spread_rad > kMaxEdgeSpreadRad) {
    result.notes.push_back("relative camera rotations disagree between views by up to " +
                           Fixed(result.extrinsics.max_edge_rotation_spread_rad * 180 / 3.14159265358979, 1) +
                           "° (inconsistent point ordering, or a pattern that moved during a view?)");
  }
  progress("bundle adjustment: RMS " + Fixed(result.summary.rms_px, 3) + " px, " +
           std::to_string(result.summary.iterations) + " iterations, variance factor " +
           Fixed(result.summary.variance_factor, 3));
  return result;
}

MultiCameraCalibration ToMultiCameraCalibration(const CalibrationData& data, const CalibrationResult& result) {
  MultiCameraCalibration out;
  const BundleAdjustmentSummary& s = result.summary;
  for (int c = 0; c < data.NumCameras(); ++c) {
    CalibratedCamera cam;
    cam.id = data.cameras[c].id;
    cam.role = data.cameras[c].role;
    cam.intrinsics = ToCameraIntrinsics(data.cameras[c].model, data.cameras[c].width, data.cameras[c].height,
                                        result.estimate.intrinsics[c]);
    solve::AssignPose(result.estimate.T_world_cam[c], &cam.T_world_cam);
    if (s.covariance_ok && c < static_cast<int>(s.intrinsics_covariance.size()) &&
        s.intrinsics_covariance[c].rows() >= static_cast<int>(cam.intrinsics.params.size())) {
      for (int i = 0; i < static_cast<int>(cam.intrinsics.params.size()); ++i) {
        cam.intrinsics_sigma.push_back(std::sqrt(std::max(0.0, s.intrinsics_covariance[c](i, i))));
      }
      Eigen::Matrix<double, 6, 1> sigma;
      for (int i = 0; i < 6; ++i) sigma(i) = std::sqrt(std::max(0.0, s.pose_covariance[c](i, i)));
      cam.pose_sigma = sigma;
    }
    if (c < static_cast<int>(s.camera_rms_px.size())) {
      cam.rms_px = s.camera_rms_px[c];
      cam.num_observations = s.camera_num_points[c];
    }
    out.cameras.push_back(std::move(cam));
  }
  // The cameras' joint covariance, in the file's order (data order: pose tangent, then intrinsics per camera).
  if (s.covariance_ok && s.joint_covariance.rows() == out.JointCovarianceOffset(out.cameras.size()))
    out.joint_covariance = s.joint_covariance;
  return out;
}

}  // namespace lightcap::calib
