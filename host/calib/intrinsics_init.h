// First estimate of one camera's intrinsics and of its pattern poses from planar views, without user-given guesses.
//
// 1. Principal point at the image centre, no distortion.
// 2. Starting focal lengths, each tried in turn:
//    * Zhang's closed form with that principal point (Zhang, "A flexible new technique for camera calibration",
//      PAMI 2000, §3.1, principal point known: two linear equations per homography in 1/fx², 1/fy²); when the
//      solution is negative (degenerate, nearly fronto-parallel views) its magnitude, as OpenCV's
//      initIntrinsicParams2D uses it;
//    * a sweep over field angles at the half-diagonal (5°…85° pinhole, 5°…110° fisheye), each focal scored by the
//      median reprojection error of per-view planar PnP (IPPE) on bearings unprojected with it (Kannala–Brandt:
//      its k = 0 case, the equidistant model r = f·θ), refined by golden-section search;
//    * a few fixed field angles (25°–70° pinhole, 50°–100° fisheye).
// 3. From each start, a staged single-camera bundle adjustment on at most 16 of the views: focal lengths, k1 and
//    poses (principal point held), then the Brown–Conrady coefficients. Starting from k1 = 0 with k1 held is what
//    sends strongly distorted lenses (k1 ≈ −0.4) into the weak-perspective valley f → 0; OpenCV's default
//    initialisation fails that way on cam_3 of its own 3cams set (fx ≈ 4150 px for ≈ 1130 px). The start whose
//    solution has the least median reprojection error wins; two starts reaching the same solution end the search.
// 4. Every view's pose, then every intrinsic (the rational denominator last, from the polynomial solution) on all
//    views, with the robust loss and outlier rejection of bundle_adjustment.h.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "common/geometry/rigid3.h"
#include "host/calib/bundle_adjustment.h"
#include "host/calib/calibration_data.h"

namespace lightcap::calib {

struct IntrinsicsInitOptions {
  int min_points_per_view = 6;  // fewer make a view useless for planar PnP (IPPE needs 4, noise wants more)
  int min_views = 3;            // distortion and principal point need several views (OpenCV's samples ask ≥ 3 too)
  int sweep_candidates = 40;    // log-spaced field angles
  BundleAdjustmentOptions bundle_adjustment;  // for the single-camera stages (freedom is set per stage)
  // The last single-camera stage computes its covariance (summary.intrinsics_covariance[0]): the intrinsics' σ
  // when they are not adjusted again (CalibratorOptions::joint_intrinsics false).
  bool final_covariance = false;
  bool Check(std::string* why) const;
};

struct IntrinsicsInitResult {
  bool ok = false;
  std::string message;         // why not ok, naming the camera
  std::vector<double> params;  // the model's parameters in its order
  // Per initialised view: its index and T_cam_pattern.
  std::vector<int> views;
  std::vector<Rigid3d> T_cam_pattern;
  std::string focal_source;     // "zhang" or "sweep"
  double initial_focal_px = 0;  // the focal that started the bundle adjustment
  double rms_px = 0;            // of the single-camera bundle adjustment
  BundleAdjustmentSummary summary;
};

// Initialises camera `camera` of `data` from its observations (other cameras are ignored). Never throws; not ok
// with a one-line message when the camera has fewer than min_views usable views or every estimate fails.
IntrinsicsInitResult InitializeIntrinsics(const CalibrationData& data, int camera,
                                          const IntrinsicsInitOptions& options = {});

// Zhang's closed form with a known principal point (cx, cy) and zero skew: fx, fy from plane→image homographies
// H (3×3, any scale). False when the equations give a non-positive 1/f² (degenerate views) or are singular.
bool ZhangFocalWithPrincipalPoint(const std::vector<Eigen::Matrix3d>& homographies, double cx, double cy, double* fx,
                                  double* fy);

}  // namespace lightcap::calib
