// Hand-eye calibration of T_rig_cam: reading the session's hand-eye phase, initialisation, the joint Ceres problem.
#include "host/register/hand_eye.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <set>

#include "common/base/error.h"
#include "common/geometry/rotation.h"
#include "common/io/text_file.h"
#include "common/session/handeye_files.h"
#include "common/session/probe_files.h"
#include "common/session/session_log.h"
#include "common/session/yaml_fields.h"
#include "host/solve/pose_manifold.h"
#include "host/solve/reprojection_cost.h"
#include "host/solve/solver_options.h"

namespace lightcap::host {
namespace {

using Block7 = solve::PoseBlock;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Whitened reprojection of pattern point p_pattern in the probe camera on the rig (docs/registration.md):
// solve::ReprojectionCost through T_world_cam = T_world_rig · T_rig_cam, r = (Project(K, p_cam) − observed) / σ.
// Blocks: intrinsics (CameraModel::kNumParams), T_world_rig, T_rig_cam, T_world_pattern (7 each, pose_manifold.h).
// A point outside the model's domain returns false (never a silent zero).
template <typename CameraModel>
class ProbePatternCost {
 public:
  ProbePatternCost(const Eigen::Vector2d& observed_px, double sigma_px, const Eigen::Vector3d& p_pattern)
      : reprojection_(observed_px, sigma_px, p_pattern) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* T_world_rig, const T* T_rig_cam, const T* T_world_pattern,
                  T* residuals) const {
    const T* a = T_world_rig;
    const T* b = T_rig_cam;
    T T_world_cam[7] = {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],  // q_world_rig ⊗ q_rig_cam
                        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
    lightcap::QuaternionRotatePoint(a, b + 4, T_world_cam + 4);  // R_world_rig · t_rig_cam + t_world_rig
    for (int i = 0; i < 3; ++i) T_world_cam[4 + i] += a[4 + i];
    return reprojection_(intrinsics, T_world_cam, T_world_pattern, residuals);
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px, double sigma_px,
                                     const Eigen::Vector3d& p_pattern) {
    return new ceres::AutoDiffCostFunction<ProbePatternCost, 2, CameraModel::kNumParams, 7, 7, 7>(
        new ProbePatternCost(observed_px, sigma_px, p_pattern));
  }

 private:
  solve::ReprojectionCost<CameraModel> reprojection_;
};

// A point in a fixed witness camera: solve::ReprojectionCost with the camera's blocks held constant.
ceres::CostFunction* WitnessCost(const CameraModel& model, const Eigen::Vector2d& uv, double sigma_px,
                                 const Eigen::Vector3d& p_local) {
  return std::visit(
      [&](const auto& m) -> ceres::CostFunction* {
        return solve::ReprojectionCost<std::decay_t<decltype(m)>>::Create(uv, sigma_px, p_local);
      },
      model);
}

// T_cam_pattern from pattern points by PnP on undistorted bearings (valid for any model while the points lie in
// front of the camera, z > 0): IPPE for the planar board. false when fewer than 4 points unproject in front.
bool PatternPnP(const CameraIntrinsics& camera, const std::vector<Eigen::Vector3d>& object,
                const std::vector<Eigen::Vector2d>& uv, Rigid3d* T_cam_pattern) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    Eigen::Vector3d b;
    if (!Unproject(camera, uv[i], &b).ok() || !(b.z() > 0.1)) continue;
    obj.emplace_back(object[i].x(), object[i].y(), object[i].z());
    img.emplace_back(b.x() / b.z(), b.y() / b.z());
  }
  if (obj.size() < 4) return false;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
    return false;
  }
  const Eigen::Vector3d aa(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!aa.allFinite() || !t.allFinite()) return false;
  *T_cam_pattern = Rigid3d::FromAngleAxisTranslation(aa, t);
  return true;
}

// Area centroid (pixels) of the image of a pattern circle (centre `centre`, diameter `diameter` in the pattern
// plane z = 0) in the camera at T_cam_pattern: its boundary through the exact camera model as a 64-gon, shoelace
// centroid. nullopt when a boundary point does not project.
std::optional<Eigen::Vector2d> ProjectedDiskCentroid(const CameraIntrinsics& camera, const Rigid3d& T_cam_pattern,
                                                     const Eigen::Vector3d& centre, double diameter) {
  constexpr int kSides = 64;
  std::array<Eigen::Vector2d, kSides> poly;
  for (int i = 0; i < kSides; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kSides;
    const Eigen::Vector3d p = centre + 0.5 * diameter * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const std::optional<Eigen::Vector2d> uv = Project(camera, T_cam_pattern * p);
    if (!uv) return std::nullopt;
    poly[static_cast<std::size_t>(i)] = *uv;
  }
  double area2 = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = 0; i < kSides; ++i) {
    const Eigen::Vector2d& p = poly[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& q = poly[static_cast<std::size_t>((i + 1) % kSides)];
    const double cross = p.x() * q.y() - q.x() * p.y();
    area2 += cross;
    c += (p + q) * cross;
  }
  if (!(std::abs(area2) > 0)) return std::nullopt;
  return c / (3.0 * area2);
}

// A circle detector finds the centroid of each circle's image, which is not the image of its centre (perspective
// and distortion): the difference, predicted at the board pose that the points themselves give (fisheye PnP), is
// subtracted, twice (the pose from the biased points is off by a fraction of the bias; a second pass takes the
// remainder to second order). Returns false (points unchanged) when no pose is found.
bool CorrectCircleCentroids(const CameraIntrinsics& camera, const CalibrationPattern& pattern,
                            const std::vector<int>& point_ids, std::vector<Eigen::Vector2d>* uv) {
  const std::vector<Eigen::Vector3d> all = pattern.ObjectPoints();
  std::vector<Eigen::Vector3d> object;
  for (const int id : point_ids) object.push_back(all[static_cast<std::size_t>(id)]);
  const std::vector<Eigen::Vector2d> detected = *uv;
  for (int pass = 0; pass < 2; ++pass) {
    Rigid3d T_cam_pattern;
    if (!PatternPnP(camera, object, *uv, &T_cam_pattern)) return false;
    std::vector<Eigen::Vector2d> corrected(detected.size());
    for (std::size_t k = 0; k < detected.size(); ++k) {
      const std::optional<Eigen::Vector2d> centroid =
          ProjectedDiskCentroid(camera, T_cam_pattern, object[k], pattern.circle_diameter_m);
      const std::optional<Eigen::Vector2d> centre = Project(camera, T_cam_pattern * object[k]);
      if (!centroid || !centre) return false;
      corrected[k] = detected[k] - (*centroid - *centre);
    }
    *uv = std::move(corrected);
  }
  return true;
}

// Chordal mean of rotations (sign-aligned quaternion sum) and mean of translations.
// The mean of the per-station guesses: chordal rotation mean (common/geometry), mean translation.
Rigid3d MeanPose(const std::vector<Rigid3d>& poses) {
  std::vector<Eigen::Quaterniond> q;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const Rigid3d& T : poses) {
    q.push_back(T.rotation);
    t += T.translation;
  }
  return Rigid3d(AverageRotations(q).value_or(poses.front().rotation), t / static_cast<double>(poses.size()));
}

std::string LogName(const session::SessionPaths& paths) { return paths.LogDir().string(); }

}  // namespace

bool HandEyeOptions::Check(std::string* why) const {
  const auto fail = [&](const char* field) {
    if (why != nullptr) *why = std::string(field) + " must be finite and > 0";
    return false;
  };
  if (!(window_s > 0 && std::isfinite(window_s))) return fail("window_s");
  if (!(default_marker_sigma_px > 0 && std::isfinite(default_marker_sigma_px))) return fail("default_marker_sigma_px");
  if (!(default_pattern_sigma_px > 0 && std::isfinite(default_pattern_sigma_px))) {
    return fail("default_pattern_sigma_px");
  }
  if (!(huber_sigma > 0 && std::isfinite(huber_sigma))) return fail("huber_sigma");
  if (!detector.Check(why)) return false;
  if (min_probe_points < 4) {
    if (why != nullptr) *why = "min_probe_points must be ≥ 4";
    return false;
  }
  return true;
}

Eigen::Matrix<double, 6, 1> HandEyeResult::PoseSigma() const { return covariance.diagonal().cwiseSqrt(); }

HandEyeInput ReadHandEyeInput(const session::SessionPaths& paths, const Studio& studio,
                              const std::vector<reg::WitnessCamera>& witnesses, const HandEyeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw InputError("handeye options: " + why);
  HandEyeInput in;
  if (!studio.rig) throw InputError(InputLocation{paths.StudioYaml().string(), 0, "rig"}, "the studio has no rig");
  in.rig = *studio.rig;
  in.pattern = studio.pattern;
  const std::vector<const StudioCamera*> probes = studio.CamerasWithRole(CameraRole::kProbe);
  if (probes.empty() || !probes.front()->HasIntrinsicParams()) {
    throw InputError(InputLocation{paths.StudioYaml().string(), 0, "cameras"},
                     "the hand-eye calibration needs the probe camera with its intrinsic params");
  }
  in.probe_id = probes.front()->id;
  in.probe_intrinsics = probes.front()->intrinsics;
  in.witnesses = witnesses;
  const int num_points = in.pattern.rows * in.pattern.cols;

  // One pass over the log: the phase, and the complete pattern detections of the witness units inside it.
  std::map<std::string, int> camera_of_unit;
  std::map<std::string, int> camera_of_id;
  for (std::size_t c = 0; c < witnesses.size(); ++c) {
    camera_of_id[witnesses[c].id] = static_cast<int>(c);
    if (!witnesses[c].unit_id.empty()) camera_of_unit[witnesses[c].unit_id] = static_cast<int>(c);
  }
  std::vector<std::vector<Eigen::Vector2d>> sum(
      witnesses.size(), std::vector<Eigen::Vector2d>(static_cast<std::size_t>(num_points), Eigen::Vector2d::Zero()));
  std::vector<int> frames(witnesses.size(), 0);
  std::vector<double> sigma_sum(witnesses.size(), 0.0);
  bool begun = false, ended = false;
  session::SessionLogReader reader(paths);
  v1::SessionRecord record;
  while (reader.Next(&record)) {
    if (record.has_phase() && record.phase().phase() == v1::PHASE_HAND_EYE) {
      if (record.phase().begin() && !ended) begun = true;
      if (!record.phase().begin() && begun) ended = true;
      continue;
    }
    if (!record.has_envelope()) continue;
    const v1::Envelope& env = record.envelope();
    const std::string& unit = env.header().unit_id();
    if (env.has_hello()) {
      const auto it = camera_of_id.find(env.hello().camera_id());
      if (it != camera_of_id.end()) camera_of_unit[unit] = it->second;
      continue;
    }
    if (!begun || ended || !env.has_features() || !env.features().has_pattern()) continue;
    const v1::PatternDetection& p = env.features().pattern();
    const auto cam = camera_of_unit.find(unit);
    if (cam == camera_of_unit.end() || p.point_index_size() != 0 || p.xy_size() != 2 * num_points ||
        static_cast<int>(p.rows()) != in.pattern.rows || static_cast<int>(p.cols()) != in.pattern.cols) {
      continue;
    }
    const std::size_t c = static_cast<std::size_t>(cam->second);
    bool finite = true;
    for (const double v : p.xy()) finite = finite && std::isfinite(v);
    if (!finite) continue;
    for (int k = 0; k < num_points; ++k)
      sum[c][static_cast<std::size_t>(k)] += Eigen::Vector2d(p.xy(2 * k), p.xy(2 * k + 1));
    sigma_sum[c] += p.sigma_px() > 0 && std::isfinite(p.sigma_px()) ? p.sigma_px() : options.default_pattern_sigma_px;
    ++frames[c];
  }
  if (!begun) {
    throw InputError(LogName(paths) + ": no hand-eye phase (PHASE_HAND_EYE) in the session log: record one (docs/" +
                     "registration.md \"Hand-eye session data\")");
  }
  for (std::size_t c = 0; c < witnesses.size(); ++c) {
    if (frames[c] == 0) continue;
    WitnessPatternView v;
    v.camera = static_cast<int>(c);
    v.frames = frames[c];
    v.sigma_px = sigma_sum[c] / frames[c] / std::sqrt(static_cast<double>(frames[c]));
    for (const Eigen::Vector2d& s : sum[c]) v.uv_px.push_back(s / frames[c]);
    in.witness_pattern.push_back(std::move(v));
  }
  if (in.witness_pattern.empty()) {
    throw InputError(LogName(paths) + ": the pattern is not seen by the witness cameras in the hand-eye phase (no " +
                     "complete pattern detection of a calibrated witness camera)");
  }

  std::error_code ec;
  if (!std::filesystem::exists(paths.HandEyeCapturesYaml(), ec)) {
    throw InputError(paths.HandEyeCapturesYaml().string() + ": missing: the hand-eye phase has no station list");
  }
  const session::ProbeCaptures stations = session::ReadProbeCaptures(paths.HandEyeCapturesYaml());
  if (stations.captures.empty()) {
    throw InputError(InputLocation{paths.HandEyeCapturesYaml().string(), 0, "captures"}, "no hand-eye station");
  }
  // The probe's view of the pattern: the points file (simulated features level) or every station's image.
  std::map<int, session::HandEyeCapturePoints> points_of;
  const bool from_images = !std::filesystem::exists(paths.HandEyePointsYaml(), ec);
  if (!from_images) {
    const session::HandEyePoints points = session::ReadHandEyePoints(paths.HandEyePointsYaml(), num_points);
    if (points.camera_id != in.probe_id) {
      throw InputError(InputLocation{paths.HandEyePointsYaml().string(), 0, "camera"},
                       "'" + points.camera_id + "' is not the studio's probe camera '" + in.probe_id + "'");
    }
    for (const session::HandEyeCapturePoints& c : points.captures) points_of[c.index] = c;
  } else {
    bool any_image = false;
    for (const session::ProbeCapture& c : stations.captures) {
      any_image = any_image || std::filesystem::exists(
                                   paths.root() / session::SessionPaths::RelativeHandEyeImage(c.probe_index), ec);
    }
    if (!any_image) {
      throw InputError(paths.HandEyePointsYaml().string() +
                       ": missing, and no station image handeye/capture_NNNN.png either: the probe's view of the "
                       "pattern is needed");
    }
  }
  const reg::MarkerLog markers(paths, witnesses, options.default_marker_sigma_px);
  for (const session::ProbeCapture& c : stations.captures) {
    HandEyeStationInput s;
    s.index = c.probe_index;
    s.capture_timestamp_ns = c.capture_timestamp_ns;
    s.markers = markers.Window(c.capture_timestamp_ns, options.window_s);
    if (from_images) {
      s.image_file = session::SessionPaths::RelativeHandEyeImage(c.probe_index);
      const std::filesystem::path path = paths.root() / s.image_file;
      const std::string name = "station " + std::to_string(c.probe_index) + ": " + path.string() + ": ";
      if (!std::filesystem::exists(path, ec)) {
        s.problem = name + "missing";
      } else {
        const cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
        if (image.empty()) throw InputError(InputLocation{path.string(), 0, ""}, "cannot read the image");
        const PatternDetection d = DetectPattern(image, in.pattern, options.detector);
        s.method = d.method;
        if (d.found) {
          s.probe_px = d.image_points;
          s.point_ids = d.point_ids;
          s.probe_sigma_px = options.default_pattern_sigma_px;
          if (options.correct_circle_centroids && in.pattern.kind == PatternKind::kAsymmetricCircles &&
              !CorrectCircleCentroids(in.probe_intrinsics, in.pattern, s.point_ids, &s.probe_px)) {
            s.problem = name + "the detected board gives no pose (fisheye PnP failed)";
            s.probe_px.clear();
            s.point_ids.clear();
          }
        } else {
          s.problem = name + d.message;
        }
      }
    } else if (const auto it = points_of.find(c.probe_index); it != points_of.end()) {
      s.probe_px = it->second.points;
      s.point_ids = it->second.point_ids;
      s.probe_sigma_px = it->second.sigma_px > 0 ? it->second.sigma_px : options.default_pattern_sigma_px;
    }
    in.stations.push_back(std::move(s));
  }
  return in;
}

HandEyeResult SolveHandEye(const HandEyeInput& in, const HandEyeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw InputError("handeye options: " + why);
  if (in.witness_pattern.empty()) throw InputError("the pattern is not seen by the witness cameras");
  if (!std::holds_alternative<KannalaBrandt>(in.probe_intrinsics.model)) {
    throw InputError("the probe camera '" + in.probe_id + "' must be kannala_brandt");
  }
  const std::vector<Eigen::Vector3d> object = in.pattern.ObjectPoints();
  HandEyeResult result;

  // T_world_pattern: PnP in the witness camera whose mean detection is the most precise, then refined below.
  std::size_t best_view = 0;
  for (std::size_t v = 1; v < in.witness_pattern.size(); ++v) {
    if (in.witness_pattern[v].sigma_px < in.witness_pattern[best_view].sigma_px) best_view = v;
  }
  const WitnessPatternView& ref_view = in.witness_pattern[best_view];
  const reg::WitnessCamera& ref_cam = in.witnesses[static_cast<std::size_t>(ref_view.camera)];
  Rigid3d T_cam_pattern;
  if (!PatternPnP(ref_cam.intrinsics, object, ref_view.uv_px, &T_cam_pattern)) {
    throw InputError("the pattern's pose in witness camera " + ref_cam.id + " could not be found (PnP failed)");
  }
  const Rigid3d T_world_pattern0 = ref_cam.T_world_cam * T_cam_pattern;

  // Per station: the rig pose (registration) and the probe's fisheye PnP → one T_rig_cam each.
  reg::RegistrationOptions reg_options;
  reg_options.window_s = options.window_s;
  reg_options.default_sigma_px = options.default_marker_sigma_px;
  std::vector<reg::RigPoseEstimate> rig_estimates(in.stations.size());
  std::vector<Rigid3d> rig_cam_guesses;
  std::string problems;
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    const HandEyeStationInput& st = in.stations[s];
    HandEyeStationResult r;
    r.index = st.index;
    r.probe_points = static_cast<int>(st.probe_px.size());
    const std::string name = "station " + std::to_string(st.index) + ": ";
    rig_estimates[s] = reg::EstimateRigPose(in.rig, in.witnesses, st.markers, reg_options);
    const reg::RigPoseEstimate& e = rig_estimates[s];
    Rigid3d T_probe_pattern;
    if (!st.problem.empty()) {
      r.problem = st.problem;  // names the station and its image
    } else if (!e.ok) {
      r.problem = name + e.problem;
    } else if (r.probe_points < options.min_probe_points) {
      r.problem = name + "the probe saw " + std::to_string(r.probe_points) + " pattern points (need " +
                  std::to_string(options.min_probe_points) + ")";
    } else {
      std::vector<Eigen::Vector3d> obj;
      for (const int id : st.point_ids) obj.push_back(object[static_cast<std::size_t>(id)]);
      if (!PatternPnP(in.probe_intrinsics, obj, st.probe_px, &T_probe_pattern)) {
        r.problem = name + "the probe's view of the pattern gives no pose (fisheye PnP failed)";
      }
    }
    if (e.ok) r.T_world_rig = e.T_world_rig;
    if (r.problem.empty()) {
      r.used = true;
      r.observations = static_cast<int>(e.used.size());
      std::set<int> used_markers;
      for (const reg::AssignedObservation& a : e.used) used_markers.insert(a.marker);
      r.markers = static_cast<int>(used_markers.size());
      rig_cam_guesses.push_back(e.T_world_rig.Inverse() * T_world_pattern0 * T_probe_pattern.Inverse());
      ++result.usable_stations;
    } else {
      problems += (problems.empty() ? "" : "; ") + r.problem;
    }
    result.stations.push_back(std::move(r));
  }
  if (result.usable_stations == 0) throw InputError("no usable hand-eye station: " + problems);

  // The joint problem.
  Block7 rig_cam = solve::ToPoseBlock(MeanPose(rig_cam_guesses));
  Block7 pattern = solve::ToPoseBlock(T_world_pattern0);
  std::vector<Block7> rigs(in.stations.size());
  std::vector<Block7> cam_poses(in.witnesses.size());
  std::vector<std::vector<double>> cam_params(in.witnesses.size());
  for (std::size_t c = 0; c < in.witnesses.size(); ++c) {
    cam_poses[c] = solve::ToPoseBlock(in.witnesses[c].T_world_cam);
    cam_params[c] = in.witnesses[c].intrinsics.params;
  }
  std::vector<double> probe_params = in.probe_intrinsics.params;
  solve::PoseManifold pose_manifold;  // outlives the problem, which does not own it
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ceres::HuberLoss* loss = new ceres::HuberLoss(options.huber_sigma);  // owned by the problem (TAKE_OWNERSHIP)
  std::set<int> cameras_used;
  struct Kind {
    int probe = 0, marker = 0, pattern = 0;
  } counts;
  std::vector<ceres::ResidualBlockId> probe_blocks, marker_blocks, pattern_blocks;
  std::vector<std::vector<ceres::ResidualBlockId>> probe_blocks_of(in.stations.size());
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    if (!result.stations[s].used) continue;
    const HandEyeStationInput& st = in.stations[s];
    rigs[s] = solve::ToPoseBlock(rig_estimates[s].T_world_rig);
    const reg::RigPoseEstimate& e = rig_estimates[s];
    for (std::size_t k = 0; k < e.used.size(); ++k) {
      const reg::AssignedObservation& a = e.used[k];
      const reg::MarkerObservation& o = st.markers[static_cast<std::size_t>(a.observation)];
      const std::size_t c = static_cast<std::size_t>(o.camera);
      // The unit measured the sphere's silhouette centroid; the cost projects the centre: observed − δ
      // (host/register/sphere_centroid.h, δ at the station's registered pose).
      const Eigen::Vector2d centre_px = o.uv_px - e.sphere_offset_px[k];
      marker_blocks.push_back(
          problem.AddResidualBlock(WitnessCost(in.witnesses[c].intrinsics.model, centre_px, o.sigma_px,
                                               in.rig.markers[static_cast<std::size_t>(a.marker)].position_rig_m),
                                   loss, cam_params[c].data(), cam_poses[c].data(), rigs[s].data()));
      cameras_used.insert(o.camera);
    }
    for (std::size_t k = 0; k < st.probe_px.size(); ++k) {
      const ceres::ResidualBlockId id = problem.AddResidualBlock(
          ProbePatternCost<KannalaBrandt>::Create(st.probe_px[k], st.probe_sigma_px,
                                                  object[static_cast<std::size_t>(st.point_ids[k])]),
          loss, probe_params.data(), rigs[s].data(), rig_cam.data(), pattern.data());
      probe_blocks.push_back(id);
      probe_blocks_of[s].push_back(id);
    }
    problem.SetManifold(rigs[s].data(), &pose_manifold);
  }
  for (const WitnessPatternView& v : in.witness_pattern) {
    const std::size_t c = static_cast<std::size_t>(v.camera);
    for (std::size_t k = 0; k < v.uv_px.size(); ++k) {
      pattern_blocks.push_back(
          problem.AddResidualBlock(WitnessCost(in.witnesses[c].intrinsics.model, v.uv_px[k], v.sigma_px, object[k]),
                                   loss, cam_params[c].data(), cam_poses[c].data(), pattern.data()));
    }
    cameras_used.insert(v.camera);
  }
  problem.SetManifold(rig_cam.data(), &pose_manifold);
  problem.SetManifold(pattern.data(), &pose_manifold);
  problem.SetParameterBlockConstant(probe_params.data());
  for (const int c : cameras_used) {
    problem.SetParameterBlockConstant(cam_params[static_cast<std::size_t>(c)].data());
    problem.SetParameterBlockConstant(cam_poses[static_cast<std::size_t>(c)].data());
  }
  const ceres::Solver::Options solver_options =
      solve::DenseSolverOptions(ceres::DENSE_SCHUR, 100, {1e-12, 1e-12, 1e-12});
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) throw InputError("the hand-eye problem did not converge: " + summary.message);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.final_cost = summary.final_cost;
  result.residuals = summary.num_residuals;
  result.T_rig_cam = solve::FromPoseBlock(rig_cam);
  result.T_world_pattern = solve::FromPoseBlock(pattern);

  // RMS per coordinate in pixels: whitened residuals × σ.
  const auto rms = [&](const std::vector<ceres::ResidualBlockId>& ids,
                       const std::function<double(std::size_t)>& sigma) {
    double ss = 0;
    int n = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      double r[2];
      double cost = 0;
      if (!problem.EvaluateResidualBlock(ids[i], false, &cost, r, nullptr)) continue;
      const double s = sigma(i);
      ss += (r[0] * r[0] + r[1] * r[1]) * s * s;
      n += 2;
    }
    return n > 0 ? std::sqrt(ss / n) : 0.0;
  };
  std::vector<double> marker_sigma, pattern_sigma;
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    if (!result.stations[s].used) continue;
    for (const reg::AssignedObservation& a : rig_estimates[s].used) {
      marker_sigma.push_back(in.stations[s].markers[static_cast<std::size_t>(a.observation)].sigma_px);
    }
    result.stations[s].T_world_rig = solve::FromPoseBlock(rigs[s]);
    const double sigma = in.stations[s].probe_sigma_px;
    result.stations[s].rms_px = rms(probe_blocks_of[s], [&](std::size_t) { return sigma; });
  }
  for (const WitnessPatternView& v : in.witness_pattern) {
    for (std::size_t k = 0; k < v.uv_px.size(); ++k) pattern_sigma.push_back(v.sigma_px);
  }
  std::vector<double> probe_sigma;
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    for (std::size_t k = 0; k < probe_blocks_of[s].size(); ++k) probe_sigma.push_back(in.stations[s].probe_sigma_px);
  }
  result.rms_probe_px = rms(probe_blocks, [&](std::size_t i) { return probe_sigma[i]; });
  result.rms_witness_markers_px = rms(marker_blocks, [&](std::size_t i) { return marker_sigma[i]; });
  result.rms_witness_pattern_px = rms(pattern_blocks, [&](std::size_t i) { return pattern_sigma[i]; });

  // Covariance of T_rig_cam in its tangent space (whitened residuals: no scaling by the cost).
  ceres::Covariance covariance(solve::DenseCovarianceOptions(solve::CovarianceRank::kPseudoInverse));
  const std::vector<std::pair<const double*, const double*>> blocks = {{rig_cam.data(), rig_cam.data()}};
  if (!covariance.Compute(blocks, &problem)) throw InputError("the covariance of T_rig_cam could not be computed");
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> cov;
  covariance.GetCovarianceBlockInTangentSpace(rig_cam.data(), rig_cam.data(), cov.data());
  result.covariance_problem = cov;
  result.covariance = cov;

  // First-order propagation of the witness cameras' own covariance (calibration.yaml's joint covariance, else their
  // σs as independent): x̂(θ) solves the normal equations, so dx/dθ = −H⁻¹·Jₓᵀ·J_θ with H = JₓᵀJₓ, and
  // Σ_x += (dx/dθ)·Σ_θ·(dx/dθ)ᵀ (PropagateWitnessCovariance), θ per camera [pose tangent, intrinsics].
  if (options.propagate_witness_sigma) {
    std::vector<double*> state = {rig_cam.data(), pattern.data()};
    for (std::size_t s = 0; s < in.stations.size(); ++s) {
      if (result.stations[s].used) state.push_back(rigs[s].data());
    }
    std::vector<double*> witness_blocks;
    std::vector<int> block_camera;  // per used camera, in the order of witness_blocks (pose then intrinsics)
    for (const int c : cameras_used) {
      const reg::WitnessCamera& w = in.witnesses[static_cast<std::size_t>(c)];
      const bool known = w.pose_sigma.maxCoeff() > 0 || w.intrinsics_sigma.size() == w.intrinsics.params.size() ||
                         !w.covariance_with.empty();
      if (!known) continue;
      double* pose = cam_poses[static_cast<std::size_t>(c)].data();
      problem.SetManifold(pose, &pose_manifold);
      problem.SetParameterBlockVariable(pose);
      double* intrinsics = cam_params[static_cast<std::size_t>(c)].data();
      problem.SetParameterBlockVariable(intrinsics);
      witness_blocks.push_back(pose);
      witness_blocks.push_back(intrinsics);
      block_camera.push_back(c);
    }
    if (!witness_blocks.empty()) {
      ceres::Problem::EvaluateOptions eval;
      eval.parameter_blocks = state;
      eval.parameter_blocks.insert(eval.parameter_blocks.end(), witness_blocks.begin(), witness_blocks.end());
      eval.apply_loss_function = true;
      ceres::CRSMatrix crs;
      problem.Evaluate(eval, nullptr, nullptr, nullptr, &crs);
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
      for (int r = 0; r < crs.num_rows; ++r) {
        for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k) {
          J(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
        }
      }
      const int nx = 6 * static_cast<int>(state.size());
      const int nt = crs.num_cols - nx;
      const Eigen::MatrixXd Jx = J.leftCols(nx);
      const Eigen::MatrixXd Jt = J.rightCols(nt);
      const Eigen::MatrixXd H = Jx.transpose() * Jx;
      const Eigen::MatrixXd dx = -H.ldlt().solve(Jx.transpose() * Jt);
      std::vector<Eigen::MatrixXd> G(in.witnesses.size());
      int col = 0;
      for (const int c : block_camera) {
        const int n = 6 + static_cast<int>(in.witnesses[static_cast<std::size_t>(c)].intrinsics.params.size());
        G[static_cast<std::size_t>(c)] = dx.block(0, col, 6, n);  // T_rig_cam's rows
        col += n;
      }
      const Eigen::MatrixXd propagated = PropagateWitnessCovariance(in.witnesses, G);
      if (propagated.rows() == 6 && propagated.allFinite()) result.covariance += propagated;
    }
  }
  result.covariance = 0.5 * (result.covariance + result.covariance.transpose()).eval();
  if (!result.covariance.allFinite()) throw InputError("the covariance of T_rig_cam is not finite");
  return result;
}

std::string HandEyeToYaml(const HandEyeResult& r) {
  using session::YamlNumber;
  std::string out =
      "# lightcap hand-eye calibration of T_rig_cam; format: docs/registration.md, \"out/hand_eye.yaml\".\n";
  out += "format: " + std::string(kHandEyeOutputFormat) + "\n";
  out += "T_rig_cam: " + session::YamlPose(r.T_rig_cam) + "\n";
  const Eigen::Matrix<double, 6, 1> sigma = r.PoseSigma();
  out += "pose_sigma: " + session::YamlNumbers(std::vector<double>(sigma.data(), sigma.data() + 6)) + "\n";
  std::vector<double> cov;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) cov.push_back(r.covariance(i, j));
  }
  out += "covariance: " + session::YamlNumbers(cov) + "\n";
  out += "T_world_pattern: " + session::YamlPose(r.T_world_pattern) + "\n";
  std::string stations;
  for (const HandEyeStationResult& s : r.stations) {
    if (!s.used) continue;
    stations += std::string(stations.empty() ? "" : ", ") + "{index: " + std::to_string(s.index) +
                ", rms_px: " + YamlNumber(s.rms_px) + ", probe_points: " + std::to_string(s.probe_points) +
                ", markers: " + std::to_string(s.markers) + "}";
  }
  out += "stations: [" + stations + "]\n";
  out += "rms_px: {probe: " + YamlNumber(r.rms_probe_px) +
         ", witness_markers: " + YamlNumber(r.rms_witness_markers_px) +
         ", witness_pattern: " + YamlNumber(r.rms_witness_pattern_px) + "}\n";
  return out;
}

void WriteHandEyeFile(const HandEyeResult& result, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, HandEyeToYaml(result));
}

}  // namespace lightcap::host
