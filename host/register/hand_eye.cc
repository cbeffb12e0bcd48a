// Hand-eye calibration of T_rig_cam, the solve (docs/registration.md "Hand-eye calibration of T_rig_cam"): the
// initial guesses (the pattern's pose, each station's rig pose and probe PnP), the joint Ceres problem, its RMS and
// the covariance of T_rig_cam with the witnesses' propagated. The input is read by hand_eye_input.cc.
#include "host/register/hand_eye.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <set>

#include "common/base/error.h"
#include "common/geometry/rotation.h"
#include "common/io/text_file.h"
#include "common/session/yaml_fields.h"
#include "host/register/hand_eye_pnp.h"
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

namespace {

// T_world_pattern: PnP in the witness camera whose mean detection is the most precise (refined by the joint
// problem).
Rigid3d InitialPatternPose(const HandEyeInput& in, const std::vector<Eigen::Vector3d>& object) {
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
  return ref_cam.T_world_cam * T_cam_pattern;
}

// Per station: the rig pose (registration) and the probe's fisheye PnP → one T_rig_cam guess each
// (*rig_cam_guesses); result->stations and usable_stations filled. InputError when no station is usable.
void InitialStations(const HandEyeInput& in, const HandEyeOptions& options, const std::vector<Eigen::Vector3d>& object,
                     const Rigid3d& T_world_pattern0, std::vector<reg::RigPoseEstimate>* rig_estimates,
                     std::vector<Rigid3d>* rig_cam_guesses, HandEyeResult* result) {
  reg::RegistrationOptions reg_options;
  reg_options.window_s = options.window_s;
  reg_options.default_sigma_px = options.default_marker_sigma_px;
  rig_estimates->assign(in.stations.size(), {});
  std::string problems;
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    const HandEyeStationInput& st = in.stations[s];
    HandEyeStationResult r;
    r.index = st.index;
    r.probe_points = static_cast<int>(st.probe_px.size());
    const std::string name = "station " + std::to_string(st.index) + ": ";
    (*rig_estimates)[s] = reg::EstimateRigPose(in.rig, in.witnesses, st.markers, reg_options);
    const reg::RigPoseEstimate& e = (*rig_estimates)[s];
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
      rig_cam_guesses->push_back(e.T_world_rig.Inverse() * T_world_pattern0 * T_probe_pattern.Inverse());
      ++result->usable_stations;
    } else {
      problems += (problems.empty() ? "" : "; ") + r.problem;
    }
    result->stations.push_back(std::move(r));
  }
  if (result->usable_stations == 0) throw InputError("no usable hand-eye station: " + problems);
}

// The joint problem of hand_eye.h: its parameter blocks (which it does not own) and its residual blocks by kind.
struct JointProblem {
  Block7 rig_cam, pattern;
  std::vector<Block7> rigs;       // per station
  std::vector<Block7> cam_poses;  // per witness
  std::vector<std::vector<double>> cam_params;
  std::vector<double> probe_params;
  solve::PoseManifold pose_manifold;  // outlives the problem, which does not own it
  std::unique_ptr<ceres::Problem> problem;
  std::set<int> cameras_used;
  std::vector<ceres::ResidualBlockId> probe_blocks, marker_blocks, pattern_blocks;
  std::vector<std::vector<ceres::ResidualBlockId>> probe_blocks_of;  // per station
};

// The residuals of the usable stations' markers and probe points and of the witnesses' pattern views, the witness
// cameras and the probe intrinsics held constant.
void BuildJointProblem(const HandEyeInput& in, const HandEyeOptions& options,
                       const std::vector<Eigen::Vector3d>& object,
                       const std::vector<reg::RigPoseEstimate>& rig_estimates, const HandEyeResult& result,
                       JointProblem* j) {
  j->rigs.resize(in.stations.size());
  j->cam_poses.resize(in.witnesses.size());
  j->cam_params.resize(in.witnesses.size());
  for (std::size_t c = 0; c < in.witnesses.size(); ++c) {
    j->cam_poses[c] = solve::ToPoseBlock(in.witnesses[c].T_world_cam);
    j->cam_params[c] = in.witnesses[c].intrinsics.params;
  }
  j->probe_params = in.probe_intrinsics.params;
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  j->problem = std::make_unique<ceres::Problem>(problem_options);
  ceres::Problem& problem = *j->problem;
  ceres::HuberLoss* loss = new ceres::HuberLoss(options.huber_sigma);  // owned by the problem (TAKE_OWNERSHIP)
  j->probe_blocks_of.resize(in.stations.size());
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    if (!result.stations[s].used) continue;
    const HandEyeStationInput& st = in.stations[s];
    j->rigs[s] = solve::ToPoseBlock(rig_estimates[s].T_world_rig);
    const reg::RigPoseEstimate& e = rig_estimates[s];
    for (std::size_t k = 0; k < e.used.size(); ++k) {
      const reg::AssignedObservation& a = e.used[k];
      const reg::MarkerObservation& o = st.markers[static_cast<std::size_t>(a.observation)];
      const std::size_t c = static_cast<std::size_t>(o.camera);
      // The unit measured the sphere's silhouette centroid; the cost projects the centre: observed − δ
      // (host/register/sphere_centroid.h, δ at the station's registered pose).
      const Eigen::Vector2d centre_px = o.uv_px - e.sphere_offset_px[k];
      j->marker_blocks.push_back(
          problem.AddResidualBlock(WitnessCost(in.witnesses[c].intrinsics.model, centre_px, o.sigma_px,
                                               in.rig.markers[static_cast<std::size_t>(a.marker)].position_rig_m),
                                   loss, j->cam_params[c].data(), j->cam_poses[c].data(), j->rigs[s].data()));
      j->cameras_used.insert(o.camera);
    }
    for (std::size_t k = 0; k < st.probe_px.size(); ++k) {
      const ceres::ResidualBlockId id = problem.AddResidualBlock(
          ProbePatternCost<KannalaBrandt>::Create(st.probe_px[k], st.probe_sigma_px,
                                                  object[static_cast<std::size_t>(st.point_ids[k])]),
          loss, j->probe_params.data(), j->rigs[s].data(), j->rig_cam.data(), j->pattern.data());
      j->probe_blocks.push_back(id);
      j->probe_blocks_of[s].push_back(id);
    }
    problem.SetManifold(j->rigs[s].data(), &j->pose_manifold);
  }
  for (const WitnessPatternView& v : in.witness_pattern) {
    const std::size_t c = static_cast<std::size_t>(v.camera);
    for (std::size_t k = 0; k < v.uv_px.size(); ++k) {
      j->pattern_blocks.push_back(
          problem.AddResidualBlock(WitnessCost(in.witnesses[c].intrinsics.model, v.uv_px[k], v.sigma_px, object[k]),
                                   loss, j->cam_params[c].data(), j->cam_poses[c].data(), j->pattern.data()));
    }
    j->cameras_used.insert(v.camera);
  }
  problem.SetManifold(j->rig_cam.data(), &j->pose_manifold);
  problem.SetManifold(j->pattern.data(), &j->pose_manifold);
  problem.SetParameterBlockConstant(j->probe_params.data());
  for (const int c : j->cameras_used) {
    problem.SetParameterBlockConstant(j->cam_params[static_cast<std::size_t>(c)].data());
    problem.SetParameterBlockConstant(j->cam_poses[static_cast<std::size_t>(c)].data());
  }
}

// RMS per coordinate in pixels at the solution (whitened residuals × σ): per station, and per kind.
void SolutionRms(const HandEyeInput& in, const std::vector<reg::RigPoseEstimate>& rig_estimates, const JointProblem& j,
                 HandEyeResult* result) {
  const auto rms = [&](const std::vector<ceres::ResidualBlockId>& ids,
                       const std::function<double(std::size_t)>& sigma) {
    double ss = 0;
    int n = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      double r[2];
      double cost = 0;
      if (!j.problem->EvaluateResidualBlock(ids[i], false, &cost, r, nullptr)) continue;
      const double s = sigma(i);
      ss += (r[0] * r[0] + r[1] * r[1]) * s * s;
      n += 2;
    }
    return n > 0 ? std::sqrt(ss / n) : 0.0;
  };
  std::vector<double> marker_sigma, pattern_sigma;
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    if (!result->stations[s].used) continue;
    for (const reg::AssignedObservation& a : rig_estimates[s].used) {
      marker_sigma.push_back(in.stations[s].markers[static_cast<std::size_t>(a.observation)].sigma_px);
    }
    result->stations[s].T_world_rig = solve::FromPoseBlock(j.rigs[s]);
    const double sigma = in.stations[s].probe_sigma_px;
    result->stations[s].rms_px = rms(j.probe_blocks_of[s], [&](std::size_t) { return sigma; });
  }
  for (const WitnessPatternView& v : in.witness_pattern) {
    for (std::size_t k = 0; k < v.uv_px.size(); ++k) pattern_sigma.push_back(v.sigma_px);
  }
  std::vector<double> probe_sigma;
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    for (std::size_t k = 0; k < j.probe_blocks_of[s].size(); ++k) probe_sigma.push_back(in.stations[s].probe_sigma_px);
  }
  result->rms_probe_px = rms(j.probe_blocks, [&](std::size_t i) { return probe_sigma[i]; });
  result->rms_witness_markers_px = rms(j.marker_blocks, [&](std::size_t i) { return marker_sigma[i]; });
  result->rms_witness_pattern_px = rms(j.pattern_blocks, [&](std::size_t i) { return pattern_sigma[i]; });
}

// First-order propagation of the witness cameras' own covariance (calibration.yaml's joint covariance, else their
// σs as independent) into T_rig_cam's: x̂(θ) solves the normal equations, so dx/dθ = −H⁻¹·Jₓᵀ·J_θ with H = JₓᵀJₓ,
// and Σ_x += (dx/dθ)·Σ_θ·(dx/dθ)ᵀ (PropagateWitnessCovariance), θ per camera [pose tangent, intrinsics]. Frees the
// known witnesses' blocks of j's problem. An empty matrix when no witness states a covariance.
Eigen::MatrixXd PropagatedWitnessCovariance(const HandEyeInput& in, const HandEyeResult& result, JointProblem* j) {
  ceres::Problem& problem = *j->problem;
  std::vector<double*> state = {j->rig_cam.data(), j->pattern.data()};
  for (std::size_t s = 0; s < in.stations.size(); ++s) {
    if (result.stations[s].used) state.push_back(j->rigs[s].data());
  }
  std::vector<double*> witness_blocks;
  std::vector<int> block_camera;  // per used camera, in the order of witness_blocks (pose then intrinsics)
  for (const int c : j->cameras_used) {
    const reg::WitnessCamera& w = in.witnesses[static_cast<std::size_t>(c)];
    const bool known = w.pose_sigma.maxCoeff() > 0 || w.intrinsics_sigma.size() == w.intrinsics.params.size() ||
                       !w.covariance_with.empty();
    if (!known) continue;
    double* pose = j->cam_poses[static_cast<std::size_t>(c)].data();
    problem.SetManifold(pose, &j->pose_manifold);
    problem.SetParameterBlockVariable(pose);
    double* intrinsics = j->cam_params[static_cast<std::size_t>(c)].data();
    problem.SetParameterBlockVariable(intrinsics);
    witness_blocks.push_back(pose);
    witness_blocks.push_back(intrinsics);
    block_camera.push_back(c);
  }
  if (witness_blocks.empty()) return {};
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
  return PropagateWitnessCovariance(in.witnesses, G);
}

}  // namespace

HandEyeResult SolveHandEye(const HandEyeInput& in, const HandEyeOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw InputError("handeye options: " + why);
  if (in.witness_pattern.empty()) throw InputError("the pattern is not seen by the witness cameras");
  if (!std::holds_alternative<KannalaBrandt>(in.probe_intrinsics.model)) {
    throw InputError("the probe camera '" + in.probe_id + "' must be kannala_brandt");
  }
  const std::vector<Eigen::Vector3d> object = in.pattern.ObjectPoints();
  HandEyeResult result;
  const Rigid3d T_world_pattern0 = InitialPatternPose(in, object);
  std::vector<reg::RigPoseEstimate> rig_estimates;
  std::vector<Rigid3d> rig_cam_guesses;
  InitialStations(in, options, object, T_world_pattern0, &rig_estimates, &rig_cam_guesses, &result);

  JointProblem j;
  j.rig_cam = solve::ToPoseBlock(MeanPose(rig_cam_guesses));
  j.pattern = solve::ToPoseBlock(T_world_pattern0);
  BuildJointProblem(in, options, object, rig_estimates, result, &j);
  const ceres::Solver::Options solver_options =
      solve::DenseSolverOptions(ceres::DENSE_SCHUR, 100, {1e-12, 1e-12, 1e-12});
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, j.problem.get(), &summary);
  if (!summary.IsSolutionUsable()) throw InputError("the hand-eye problem did not converge: " + summary.message);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.final_cost = summary.final_cost;
  result.residuals = summary.num_residuals;
  result.T_rig_cam = solve::FromPoseBlock(j.rig_cam);
  result.T_world_pattern = solve::FromPoseBlock(j.pattern);
  SolutionRms(in, rig_estimates, j, &result);

  // Covariance of T_rig_cam in its tangent space (whitened residuals: no scaling by the cost).
  ceres::Covariance covariance(solve::DenseCovarianceOptions(solve::CovarianceRank::kPseudoInverse));
  const std::vector<std::pair<const double*, const double*>> blocks = {{j.rig_cam.data(), j.rig_cam.data()}};
  if (!covariance.Compute(blocks, j.problem.get()))
    throw InputError("the covariance of T_rig_cam could not be computed");
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> cov;
  covariance.GetCovarianceBlockInTangentSpace(j.rig_cam.data(), j.rig_cam.data(), cov.data());
  result.covariance_problem = cov;
  result.covariance = cov;
  if (options.propagate_witness_sigma) {
    const Eigen::MatrixXd propagated = PropagatedWitnessCovariance(in, result, &j);
    if (propagated.rows() == 6 && propagated.allFinite()) result.covariance += propagated;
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
