// Intrinsics initialisation: homographies, Zhang's closed form, a focal sweep with planar PnP, staged single-camera BA.
#include "host/calib/intrinsics_init.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <variant>

#include "common/base/log.h"

namespace lightcap::calib {
namespace {

LogCategory kLog("calib");

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Field angles swept at the half-diagonal (degrees): a pinhole lens beyond 85° is not a pinhole lens any more; a
// fisheye lens reaches 90°–110° at the image corners.
constexpr double kMinFieldDeg = 5.0;
constexpr double kMaxPinholeFieldDeg = 85.0;
constexpr double kMaxFisheyeFieldDeg = 110.0;
// Bearings farther than this from the axis are left out of planar PnP on the tangent plane (tan grows too fast).
constexpr double kMaxPnpAngleRad = 80.0 * kDegToRad;
constexpr int kGoldenIterations = 30;
// Starting focals closer than 10 % (in log) to one already tried are skipped.
constexpr double kDuplicateLogFocal = 0.1;
// Two starts ended in the same solution when their focals agree to 1 % and their scores to 5 %.
constexpr double kSameFocal = 0.01;
constexpr double kSameScore = 0.05;
// Relative tolerances while comparing starts: the basin is what matters, not the last digits.
constexpr double kCandidateTolerance = 1e-8;
// Views used to compare starting focals (spread over the sequence).
constexpr int kMaxCandidateViews = 16;
// Iterations per stage while comparing starts: enough to reach the basin's floor to a few percent of the cost.
constexpr int kCandidateIterations = 50;
// Distortion coefficients free in the first stage (k1): strong barrel distortion (k1 ≈ −0.4 on 1080p witness
// lenses) left at 0 drives a focal-only solve into the weak-perspective valley f → 0.
constexpr int kStageOneDistortion = 1;
// Second stage: the Brown–Conrady coefficients (k1 k2 p1 p2 k3, the first five in both pinhole models; all four
// Kannala–Brandt ones). The rational model's denominator (k4 k5 k6) is freed only from that solution: started
// from zero it stays in the basin next to the polynomial fit, where the likelihood surface has several nearly
// equal minima (OpenCV's 3cams set: RMS 0.163 vs 0.178 px from different starts).
constexpr int kBrownConradyDistortion = 5;
// A focal outside [0.05, 100] × the half-diagonal is a field angle of ≥ 87° (pinhole) or ≤ 0.6°: not a solution.
constexpr double kMinFocalOverHalfDiagonal = 0.05;
constexpr double kMaxFocalOverHalfDiagonal = 100.0;

// One view of this camera: object points on the pattern plane and their pixels.
struct View {
  int view = -1;  // index of the view in the one-camera problem
  std::vector<cv::Point3d> object;
  std::vector<Eigen::Vector2d> image;
};

std::vector<double> ZeroDistortion(const CalibrationModel& model, double f, double cx, double cy) {
  std::vector<double> p(ModelNumParams(model), 0.0);
  p[0] = p[1] = f;
  p[2] = cx;
  p[3] = cy;
  return p;
}

// Pose of the pattern in the camera for intrinsics `params` with zero distortion: planar PnP (IPPE) on the tangent
// plane of the bearings, which is exact for noise-free data of the undistorted model. False when too few points
// are usable or OpenCV fails.
bool PlanarPose(const CalibrationModel& model, const std::vector<double>& params, const View& v,
                Rigid3d* T_cam_pattern) {
  const double f = params[0], cx = params[2], cy = params[3];
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> tangent;
  for (std::size_t i = 0; i < v.image.size(); ++i) {
    const double du = (v.image[i].x() - cx) / f, dv = (v.image[i].y() - cy) / params[1];
    if (IsFisheye(model)) {
      const double theta = std::hypot(du, dv);  // equidistant: r = f·θ
      if (theta >= kMaxPnpAngleRad) continue;
      const double s = theta > 1e-12 ? std::tan(theta) / theta : 1.0;
      tangent.emplace_back(du * s, dv * s);
    } else {
      tangent.emplace_back(du, dv);
    }
    object.push_back(v.object[i]);
  }
  if (object.size() < 4) return false;
  cv::Mat rvec, tvec;
  try {
    if (!cv::solvePnP(object, tangent, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
      return false;
    }
  } catch (const cv::Exception&) {
    return false;
  }
  const Eigen::Vector3d aa(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!aa.allFinite() || !t.allFinite()) return false;
  *T_cam_pattern = Rigid3d::FromAngleAxisTranslation(aa, t);
  return true;
}

double Median(std::vector<double> v) {
  if (v.empty()) return HUGE_VAL;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Median over views of each view's median reprojection error (pixels) for a focal f with zero distortion.
double FocalScore(const CameraToCalibrate& cam, const std::vector<View>& views, double f) {
  const double cx = 0.5 * (cam.width - 1), cy = 0.5 * (cam.height - 1);
  const std::vector<double> params = ZeroDistortion(cam.model, f, cx, cy);
  std::vector<double> view_scores;
  const double penalty = std::hypot(cam.width, cam.height);  // a point that does not project at all
  for (const View& v : views) {
    Rigid3d T;
    if (!PlanarPose(cam.model, params, v, &T)) {
      view_scores.push_back(penalty);
      continue;
    }
    std::vector<double> errors;
    for (std::size_t i = 0; i < v.image.size(); ++i) {
      Eigen::Vector2d uv;
      const bool ok =
          ProjectPoint(cam.model, params.data(), T * Eigen::Vector3d(v.object[i].x, v.object[i].y, v.object[i].z), &uv);
      errors.push_back(ok ? (uv - v.image[i]).norm() : penalty);
    }
    view_scores.push_back(Median(errors));
  }
  return Median(view_scores);
}

// The sweep over field angles: the focal of least FocalScore, refined by golden-section search on log f.
template <typename FocalOf>
double SweepFocal(const CameraToCalibrate& cam, const std::vector<View>& views, double min_field, double max_field,
                  int candidates, const FocalOf& focal_of) {
  std::vector<double> focals;
  for (int i = 0; i < candidates; ++i) {
    const double a = static_cast<double>(i) / (candidates - 1);
    focals.push_back(focal_of(min_field * std::pow(max_field / min_field, a)));
  }
  std::sort(focals.begin(), focals.end());
  std::vector<double> scores;
  for (double f : focals) scores.push_back(FocalScore(cam, views, f));
  const int best = static_cast<int>(std::min_element(scores.begin(), scores.end()) - scores.begin());
  double lo = std::log(focals[std::max(0, best - 1)]);
  double hi = std::log(focals[std::min<int>(static_cast<int>(focals.size()) - 1, best + 1)]);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double s1 = FocalScore(cam, views, std::exp(x1)), s2 = FocalScore(cam, views, std::exp(x2));
  for (int it = 0; it < kGoldenIterations; ++it) {
    if (s1 < s2) {
      hi = x2;
      x2 = x1;
      s2 = s1;
      x1 = hi - g * (hi - lo);
      s1 = FocalScore(cam, views, std::exp(x1));
    } else {
      lo = x1;
      x1 = x2;
      s1 = s2;
      x2 = lo + g * (hi - lo);
      s2 = FocalScore(cam, views, std::exp(x2));
    }
  }
  return std::exp(0.5 * (lo + hi));
}

std::vector<Eigen::Matrix3d> Homographies(const std::vector<View>& views) {
  std::vector<Eigen::Matrix3d> out;
  for (const View& v : views) {
    std::vector<cv::Point2d> plane, image;
    for (std::size_t i = 0; i < v.image.size(); ++i) {
      plane.emplace_back(v.object[i].x, v.object[i].y);
      image.emplace_back(v.image[i].x(), v.image[i].y());
    }
    try {
      const cv::Mat H = cv::findHomography(plane, image, 0);
      if (H.rows != 3) continue;
      Eigen::Matrix3d He;
      cv::cv2eigen(H, He);
      if (He.allFinite()) out.push_back(He);
    } catch (const cv::Exception&) {
    }
  }
  return out;
}

// The start of a single-camera problem: intrinsics `params`, the camera at the origin, every view's planar pose.
CalibrationEstimate SingleCameraStart(const CalibrationData& single, const std::vector<View>& views,
                                      const std::vector<double>& params) {
  CalibrationEstimate est;
  est.intrinsics = {params};
  est.T_world_cam = {Rigid3d::Identity()};
  const CalibrationModel& model = single.cameras[0].model;
  est.T_world_pattern.assign(single.observations.size(), std::nullopt);
  for (const View& v : views) {
    Rigid3d T;
    if (PlanarPose(model, params, v, &T)) est.T_world_pattern[v.view] = T;
  }
  return est;
}

// Focal-only then full bundle adjustment of one camera from *est, robust loss, no rejection (a wrong start would
// reject good points). Returns the median reprojection error over every point (a point that does not project counts
// as infinitely far), or +∞ when a solve fails or the focal leaves [0.05, 100] × the half-diagonal (a collapse
// into the weak-perspective valley, where focal length and depth trade off).
double StagedAdjust(const CalibrationData& single, const BundleAdjustmentOptions& base, double half_diag,
                    CalibrationEstimate* est) {
  BundleAdjustmentOptions stage = base;
  stage.compute_covariance = false;
  stage.outlier_threshold_sigma = 0;
  stage.final_solve_without_loss = false;
  stage.max_num_iterations = kCandidateIterations;
  stage.function_tolerance = stage.parameter_tolerance = kCandidateTolerance;
  stage.freedom = {IntrinsicsFreedom{false, true, kStageOneDistortion}};
  if (!BundleAdjust(single, stage, est).success) return HUGE_VAL;
  stage.freedom = {IntrinsicsFreedom{false, false, kBrownConradyDistortion}};
  const BundleAdjustmentSummary s = BundleAdjust(single, stage, est);
  if (!s.success) return HUGE_VAL;
  const double fx = est->intrinsics[0][0], fy = est->intrinsics[0][1];
  for (double f : {fx, fy}) {
    if (!(f > kMinFocalOverHalfDiagonal * half_diag) || !(f < kMaxFocalOverHalfDiagonal * half_diag)) return HUGE_VAL;
  }
  std::vector<double> errors;
  for (const PointResidual& r : s.residuals) errors.push_back(r.residual_px.norm());
  errors.insert(errors.end(), s.projection_failures.size(), HUGE_VAL);
  return Median(errors);
}

}  // namespace

bool IntrinsicsInitOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (min_points_per_view < 4) return fail("min_points_per_view must be ≥ 4");
  if (min_views < 1) return fail("min_views must be ≥ 1");
  if (sweep_candidates < 3) return fail("sweep_candidates must be ≥ 3");
  return bundle_adjustment.Check(why);
}

namespace {

// Zhang's normal equations with a known principal point: (a, b) = (s²/fx², s²/fy²), s returned. False when the
// equations are singular (no homography or all fronto-parallel).
bool ZhangNormalSolution(const std::vector<Eigen::Matrix3d>& homographies, double cx, double cy, Eigen::Vector2d* ab,
                         double* s_out) {
  // Work in pixels shifted to the principal point and scaled by s, so that the unknowns are O(1).
  const double s = std::max(1.0, std::hypot(cx, cy));
  Eigen::Matrix3d N;
  N << 1 / s, 0, -cx / s, 0, 1 / s, -cy / s, 0, 0, 1;
  Eigen::Matrix2d AtA = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Atb = Eigen::Vector2d::Zero();
  for (const Eigen::Matrix3d& H0 : homographies) {
    Eigen::Matrix3d H = N * H0;
    const double scale = H.leftCols<2>().norm();
    if (!(scale > 0) || !H.allFinite()) continue;
    H /= scale;
    // h1ᵀ·B·h2 = 0 and h1ᵀ·B·h1 = h2ᵀ·B·h2 with B = diag(a, b, 1), a = 1/fx², b = 1/fy².
    const Eigen::Vector3d h1 = H.col(0), h2 = H.col(1);
    const Eigen::RowVector2d r1(h1.x() * h2.x(), h1.y() * h2.y());
    const Eigen::RowVector2d r2(h1.x() * h1.x() - h2.x() * h2.x(), h1.y() * h1.y() - h2.y() * h2.y());
    const double b1 = -h1.z() * h2.z(), b2 = -(h1.z() * h1.z() - h2.z() * h2.z());
    AtA += r1.transpose() * r1 + r2.transpose() * r2;
    Atb += r1.transpose() * b1 + r2.transpose() * b2;
  }
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(AtA);
  if (!(svd.singularValues()(1) > 1e-12 * svd.singularValues()(0))) return false;
  *ab = AtA.ldlt().solve(Atb);
  *s_out = s;
  return ab->allFinite();
}

}  // namespace

bool ZhangFocalWithPrincipalPoint(const std::vector<Eigen::Matrix3d>& homographies, double cx, double cy, double* fx,
                                  double* fy) {
  Eigen::Vector2d ab;
  double s = 0;
  if (!ZhangNormalSolution(homographies, cx, cy, &ab, &s) || !(ab.x() > 0) || !(ab.y() > 0)) return false;
  *fx = s / std::sqrt(ab.x());
  *fy = s / std::sqrt(ab.y());
  return std::isfinite(*fx) && std::isfinite(*fy);
}

IntrinsicsInitResult InitializeIntrinsics(const CalibrationData& data, int camera,
                                          const IntrinsicsInitOptions& options) {
  IntrinsicsInitResult out;
  const CameraToCalibrate& cam = data.cameras[camera];
  const std::string name = CameraName(data, camera);
  std::string why;
  if (!options.Check(&why)) {
    out.message = "invalid initialisation options: " + why;
    return out;
  }
  // views[i].view indexes this camera's observations in data order (the views of the one-camera problem below).
  std::vector<View> views;
  int k_obs = -1;
  for (const PatternObservation& o : data.observations) {
    if (o.camera != camera) continue;
    ++k_obs;
    if (static_cast<int>(o.point_ids.size()) < options.min_points_per_view) continue;
    View v;
    v.view = k_obs;
    for (std::size_t i = 0; i < o.point_ids.size(); ++i) {
      const Eigen::Vector3d& p = data.object_points[o.point_ids[i]];
      v.object.emplace_back(p.x(), p.y(), p.z());
      v.image.push_back(o.image_points[i]);
    }
    views.push_back(std::move(v));
  }
  if (static_cast<int>(views.size()) < options.min_views) {
    out.message = name + ": " + std::to_string(views.size()) + " usable view(s) of the pattern, need at least " +
                  std::to_string(options.min_views) + " to estimate its intrinsics (a usable view has ≥ " +
                  std::to_string(options.min_points_per_view) + " points)";
    return out;
  }
  const double cx = 0.5 * (cam.width - 1), cy = 0.5 * (cam.height - 1);
  const double half_diag = 0.5 * std::hypot(cam.width, cam.height);
  const bool fisheye = IsFisheye(cam.model);

  // Starting focal lengths: the best of the sweep, Zhang's closed form (pinhole), and a few field angles, so that
  // a misleading sweep or closed form on weak geometry (nearly fronto-parallel views, strong distortion) is
  // outvoted by the bundle adjustment's own verdict.
  const double max_field = (fisheye ? kMaxFisheyeFieldDeg : kMaxPinholeFieldDeg) * kDegToRad;
  const double min_field = kMinFieldDeg * kDegToRad;
  auto focal_of = [&](double field) { return half_diag / (fisheye ? field : std::tan(field)); };
  std::vector<std::pair<double, std::string>> starts;
  if (!fisheye) {
    const std::vector<Eigen::Matrix3d> homographies = Homographies(views);
    Eigen::Vector2d ab;
    double s = 0;
    if (ZhangNormalSolution(homographies, cx, cy, &ab, &s) && ab.x() != 0 && ab.y() != 0) {
      // A negative 1/f² means degenerate views; its magnitude (what OpenCV's initIntrinsicParams2D uses) is still
      // a candidate, judged like the others.
      const double fz = s / std::sqrt(std::sqrt(std::abs(ab.x() * ab.y())));
      starts.emplace_back(fz, ab.x() > 0 && ab.y() > 0 ? "zhang" : "zhang_abs");
    }
  }
  starts.emplace_back(SweepFocal(cam, views, min_field, max_field, options.sweep_candidates, focal_of), "sweep");
  for (double deg : fisheye ? std::vector<double>{50, 75, 100} : std::vector<double>{25, 40, 55, 70}) {
    starts.emplace_back(focal_of(deg * kDegToRad), "field_" + std::to_string(static_cast<int>(deg)) + "deg");
  }

  // A one-camera problem: the camera at the world origin, every view's pattern pose T_cam_pattern.
  CalibrationData single;
  single.cameras = {cam};
  single.object_points = data.object_points;
  for (const PatternObservation& o : data.observations) {
    if (o.camera != camera) continue;
    PatternObservation copy = o;
    copy.camera = 0;
    copy.view = single.NumViews();
    single.view_names.push_back(data.view_names[o.view]);
    single.observations.push_back(std::move(copy));
  }
  // Starts are compared on at most kMaxCandidateViews views spread over the sequence (the others have no pose
  // in the candidate estimate and are left out of its solves): the basin does not need them all.
  CalibrationData subset = single;
  if (static_cast<int>(views.size()) > kMaxCandidateViews) {
    subset.observations.clear();
    for (int i = 0; i < kMaxCandidateViews; ++i) {
      const View& v = views[(i * views.size()) / kMaxCandidateViews];
      subset.observations.push_back(single.observations[v.view]);
    }
  }
  double best_score = HUGE_VAL;
  CalibrationEstimate est;
  std::vector<double> tried;
  int agreeing = 0;  // starts that ended where the best one did
  for (const auto& [f, source] : starts) {
    if (!std::isfinite(f) || !(f > 0)) continue;
    bool duplicate = false;
    for (double t : tried) duplicate = duplicate || std::abs(std::log(f / t)) < kDuplicateLogFocal;
    if (duplicate) continue;
    tried.push_back(f);
    CalibrationEstimate candidate = SingleCameraStart(single, views, ZeroDistortion(cam.model, f, cx, cy));
    const double score = StagedAdjust(subset, options.bundle_adjustment, half_diag, &candidate);
    LC_LOG(kLog, Debug) << name << ": start " << source << " f " << f << " px → f " << candidate.intrinsics[0][0]
                        << " px, median error " << score << " px";
    if (!std::isfinite(score)) continue;
    const bool same = std::isfinite(best_score) &&
                      std::abs(std::log(candidate.intrinsics[0][0] / est.intrinsics[0][0])) < kSameFocal &&
                      std::abs(score - best_score) <= kSameScore * best_score;
    if (same) {
      ++agreeing;
    } else if (score < best_score) {
      best_score = score;
      est = candidate;
      out.focal_source = source;
      out.initial_focal_px = f;
      agreeing = 1;
    }
    // Two different starts in the same basin, and it is the best seen: the others would end there too.
    if (agreeing >= 2) break;
  }
  if (!std::isfinite(best_score)) {
    out.message = name + ": no starting focal length leads to a consistent calibration from " +
                  std::to_string(views.size()) + " views (are the views and the pattern size right?)";
    return out;
  }
  BundleAdjustmentOptions stage = options.bundle_adjustment;
  stage.compute_covariance = false;
  if (subset.observations.size() != single.observations.size()) {
    // Views outside the subset: planar poses from the winner's focal and principal point, then every pose
    // adjusted with the intrinsics held (independent small problems, quick to converge).
    const std::vector<double>& K = est.intrinsics[0];
    CalibrationEstimate full =
        SingleCameraStart(single, views, ZeroDistortion(cam.model, std::sqrt(K[0] * K[1]), K[2], K[3]));
    full.intrinsics = est.intrinsics;
    for (const PatternObservation& o : subset.observations) full.T_world_pattern[o.view] = est.T_world_pattern[o.view];
    stage.freedom = {IntrinsicsFreedom{true, false, -1}};
    stage.outlier_threshold_sigma = 0;
    if (BundleAdjust(single, stage, &full).success) est = full;
    stage = options.bundle_adjustment;
    stage.compute_covariance = false;
  }
  stage.freedom.clear();
  stage.compute_covariance = options.final_covariance;
  out.summary = BundleAdjust(single, stage, &est);
  if (!out.summary.success) {
    out.message = name + ": bundle adjustment failed: " + out.summary.message;
    return out;
  }
  out.params = est.intrinsics[0];
  out.rms_px = out.summary.rms_px;
  int k = 0;
  for (const PatternObservation& o : data.observations) {
    if (o.camera != camera) continue;
    if (est.T_world_pattern[k]) {
      out.views.push_back(o.view);
      out.T_cam_pattern.push_back(*est.T_world_pattern[k]);
    }
    ++k;
  }
  LC_LOG(kLog, Debug) << name << ": initial focal " << out.initial_focal_px << " px (" << out.focal_source
                      << "), single-camera RMS " << out.rms_px << " px over " << out.views.size() << " views";
  out.ok = true;
  return out;
}

}  // namespace lightcap::calib
