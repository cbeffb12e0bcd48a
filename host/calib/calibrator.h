// Multi-camera calibration from pattern observations: initialisation, bundle adjustment, covariance (DESIGN §2.1).
//
//   CalibrationData data = ...;                    // cameras, object points, observations per camera and view
//   CalibrationResult result = Calibrate(data);    // throws InputError naming the camera/view on bad input
//   WriteCalibrationFile(ToMultiCameraCalibration(data, result), "out/calibration.yaml");
//
// Steps: (1) every camera's intrinsics and pattern poses on its own (intrinsics_init.h, no guesses needed);
// (2) camera and pattern poses in one frame (extrinsics_init.h); (3) one bundle adjustment over everything with
// robust loss, outlier rejection and covariance (bundle_adjustment.h). A single camera skips (2).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "common/io/calibration_file.h"
#include "host/calib/bundle_adjustment.h"
#include "host/calib/calibration_data.h"
#include "host/calib/extrinsics_init.h"
#include "host/calib/intrinsics_init.h"

namespace lightcap::calib {

struct CalibrationOptions {
  IntrinsicsInitOptions intrinsics_init;
  ExtrinsicsInitOptions extrinsics_init;
  BundleAdjustmentOptions bundle_adjustment = DefaultBundleAdjustment();
  // true (DESIGN §2.1): the final bundle adjustment estimates every camera's intrinsics together with all poses.
  // false: each camera's intrinsics stay at its own single-camera calibration and only the poses are adjusted
  // jointly — OpenCV's multiview procedure (calibrateMultiview: per-camera intrinsics, then extrinsics), to
  // compare with its results; the σs are then conditional on those intrinsics.
  bool joint_intrinsics = true;
  // Called with one line per step ("camera 'cam_1': initial focal 1130 px, RMS 0.21 px"); may be empty.
  std::function<void(const std::string&)> progress;

  static BundleAdjustmentOptions DefaultBundleAdjustment() {
    BundleAdjustmentOptions o;
    o.compute_covariance = true;
    return o;
  }
  bool Check(std::string* why) const;
};

// How one camera was initialised.
struct CameraInitInfo {
  std::string focal_source;     // "zhang" or "sweep"
  double initial_focal_px = 0;  // start of its single-camera bundle adjustment
  double single_camera_rms_px = 0;
  int num_views = 0;
};

struct CalibrationResult {
  CalibrationEstimate estimate;
  CalibrationEstimate initial_estimate;  // what the final bundle adjustment started from
  BundleAdjustmentSummary summary;
  std::vector<CameraInitInfo> init;
  ExtrinsicsInitReport extrinsics;  // empty for a single camera
  // Things the user should know that did not stop the calibration (views seen by one camera, rejected points).
  std::vector<std::string> notes;
  // false when the solution does not explain the data: residuals above 10× the stated σ (variance factor > 100)
  // or more than 5 % of the points rejected — detections that contradict each other (a moved pattern, point
  // orderings that disagree between cameras). `problem` then says which camera fits worst.
  bool usable = true;
  std::string problem;
};

// Calibrates every camera of `data`. InputError, one line naming the camera or view, when the input is invalid
// (FindDataProblem), a camera never sees the pattern, has too few views, is not connected to the others, or the
// bundle adjustment fails. The result holds only finite values.
CalibrationResult Calibrate(const CalibrationData& data, const CalibrationOptions& options = {});

// The calibration file content: every camera's intrinsics, T_world_cam, σs (from the covariance: square roots of
// its diagonal, intrinsics in the model's order, pose as (ω [rad, camera frame], υ [m, world])), RMS and point count.
MultiCameraCalibration ToMultiCameraCalibration(const CalibrationData& data, const CalibrationResult& result);

}  // namespace lightcap::calib
