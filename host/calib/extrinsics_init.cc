// Extrinsics initialisation: co-visibility graph, maximum spanning tree, robust rotation averaging, linear
// translations.
#include "host/calib/extrinsics_init.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <map>
#include <set>

#include "common/base/error.h"
#include "common/geometry/rotation.h"

namespace lightcap::calib {
namespace {

bool Finite(const Rigid3d& T) { return T.rotation.coeffs().allFinite() && T.translation.allFinite(); }

Eigen::Quaterniond RobustMean(const std::vector<Eigen::Quaterniond>& qs, const std::string& what) {
  std::string why;
  const std::optional<RobustRotationAverage> avg = RobustAverageRotations(qs, {}, {}, &why);
  if (!avg || !avg->rotation.coeffs().allFinite()) {
    throw InputError("initialisation: cannot average the rotations of " + what + ": " + why);
  }
  return avg->rotation;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::string JoinNames(const CalibrationData& data, const std::vector<int>& cams) {
  std::string s;
  for (int c : cams) s += (s.empty() ? "'" : ", '") + data.cameras[c].id + "'";
  return s;
}

}  // namespace

bool ExtrinsicsInitOptions::Check(std::string* why) const {
  if (refinement_rounds < 0) {
    if (why) *why = "refinement_rounds must be ≥ 0";
    return false;
  }
  return true;
}

void InitializeExtrinsics(const CalibrationData& data, const std::vector<CameraViews>& cameras,
                          const ExtrinsicsInitOptions& options, CalibrationEstimate* estimate,
                          ExtrinsicsInitReport* report) {
  const int nc = data.NumCameras(), nv = data.NumViews();
  std::string why;
  if (!options.Check(&why)) throw InputError("invalid initialisation options: " + why);
  // view → (camera → index into cameras[c].views)
  std::vector<std::map<int, int>> seen_by(nv);
  for (int c = 0; c < nc; ++c) {
    if (cameras[c].views.empty()) {
      throw InputError(CameraName(data, c) + " never sees the pattern in a usable view: it cannot be calibrated");
    }
    for (std::size_t k = 0; k < cameras[c].views.size(); ++k) seen_by[cameras[c].views[k]][c] = static_cast<int>(k);
  }
  // Root: camera 0 (the world without a reference view), else the camera seeing the reference view best.
  int root = 0;
  if (data.world_reference) {
    int best = -1;
    for (const auto& [c, k] : seen_by[data.world_reference->view]) {
      if (cameras[c].num_points[k] > best) {
        best = cameras[c].num_points[k];
        root = c;
      }
    }
    if (best < 0)
      throw InputError("the world reference " + ViewName(data, data.world_reference->view) +
                       " is not usable by any camera");
  }
  report->root_camera = root;
  // Edge weights: shared points.
  std::vector<std::vector<int>> W(nc, std::vector<int>(nc, 0));
  for (int v = 0; v < nv; ++v) {
    if (seen_by[v].size() == 1) report->single_camera_views.push_back(v);
    for (const auto& [a, ka] : seen_by[v]) {
      for (const auto& [b, kb] : seen_by[v]) {
        if (a != b) W[a][b] += std::min(cameras[a].num_points[ka], cameras[b].num_points[kb]);
      }
    }
  }
  // Maximum spanning tree (Prim).
  std::vector<int> parent(nc, -1);
  std::vector<bool> in_tree(nc, false);
  in_tree[root] = true;
  std::vector<int> order = {root};
  for (;;) {
    int best_w = 0, best_a = -1, best_b = -1;
    for (int a : order) {
      for (int b = 0; b < nc; ++b) {
        if (!in_tree[b] && W[a][b] > best_w) {
          best_w = W[a][b];
          best_a = a;
          best_b = b;
        }
      }
    }
    if (best_b < 0) break;
    in_tree[best_b] = true;
    parent[best_b] = best_a;
    order.push_back(best_b);
    report->tree_edges.emplace_back(best_a, best_b);
    report->tree_weights.push_back(best_w);
  }
  if (static_cast<int>(order.size()) < nc) {
    // Name a camera that shares no view with any other first: that is the usual mistake.
    for (int c = 0; c < nc; ++c) {
      bool shares = false;
      for (int b = 0; b < nc; ++b) shares = shares || W[c][b] > 0;
      if (!shares) {
        throw InputError(CameraName(data, c) + " is not connected to the other cameras: none of its " +
                         std::to_string(cameras[c].views.size()) +
                         " views of the pattern is seen by another camera (a view links cameras only when at least "
                         "two of them see the pattern at the same time)");
      }
    }
    // Otherwise: groups of cameras linked among themselves but not to each other.
    std::vector<int> group(nc, -1);
    std::vector<std::vector<int>> groups;
    for (int c = 0; c < nc; ++c) {
      if (group[c] >= 0) continue;
      groups.emplace_back();
      std::vector<int> stack = {c};
      group[c] = static_cast<int>(groups.size()) - 1;
      while (!stack.empty()) {
        const int a = stack.back();
        stack.pop_back();
        groups.back().push_back(a);
        for (int b = 0; b < nc; ++b) {
          if (W[a][b] > 0 && group[b] < 0) {
            group[b] = group[c];
            stack.push_back(b);
          }
        }
      }
    }
    std::string text;
    for (std::size_t g = 0; g < groups.size(); ++g) text += (g == 0 ? "{" : ", {") + JoinNames(data, groups[g]) + "}";
    throw InputError("the cameras form " + std::to_string(groups.size()) +
                     " groups that share no view of the pattern: " + text +
                     "; show the pattern to cameras of different groups at the same time");
  }

  // Chain relative poses along the tree.
  std::vector<Rigid3d> T_root_cam(nc);
  for (std::size_t e = 0; e < report->tree_edges.size(); ++e) {
    const auto [p, c] = report->tree_edges[e];
    std::vector<Eigen::Quaterniond> rotations;
    std::vector<std::pair<int, int>> shared;  // (k in p, k in c)
    for (std::size_t kc = 0; kc < cameras[c].views.size(); ++kc) {
      const auto it = seen_by[cameras[c].views[kc]].find(p);
      if (it == seen_by[cameras[c].views[kc]].end()) continue;
      shared.emplace_back(it->second, static_cast<int>(kc));
      rotations.push_back(cameras[p].T_cam_pattern[it->second].rotation *
                          cameras[c].T_cam_pattern[kc].rotation.conjugate());
    }
    const Eigen::Quaterniond R =
        RobustMean(rotations, "the views shared by " + CameraName(data, p) + " and " + CameraName(data, c));
    for (const Eigen::Quaterniond& q : rotations) {
      report->max_edge_rotation_spread_rad = std::max(report->max_edge_rotation_spread_rad, RotationAngle(q, R));
    }
    std::vector<double> tx, ty, tz;
    for (const auto& [kp, kc] : shared) {
      const Eigen::Vector3d t = cameras[p].T_cam_pattern[kp].translation - R * cameras[c].T_cam_pattern[kc].translation;
      tx.push_back(t.x());
      ty.push_back(t.y());
      tz.push_back(t.z());
    }
    T_root_cam[c] = T_root_cam[p] * Rigid3d(R, Eigen::Vector3d(Median(tx), Median(ty), Median(tz)));
    if (!Finite(T_root_cam[c])) throw InputError("initialisation: non-finite pose of " + CameraName(data, c));
  }

  // Refinement: rotations by robust averaging, translations by linear least squares.
  std::vector<std::optional<Eigen::Quaterniond>> R_root_pattern(nv);
  std::vector<Eigen::Vector3d> t_root_pattern(nv, Eigen::Vector3d::Zero());
  auto pattern_rotations = [&]() {
    for (int v = 0; v < nv; ++v) {
      if (seen_by[v].empty()) continue;
      std::vector<Eigen::Quaterniond> qs;
      for (const auto& [c, k] : seen_by[v]) qs.push_back(T_root_cam[c].rotation * cameras[c].T_cam_pattern[k].rotation);
      R_root_pattern[v] = RobustMean(qs, ViewName(data, v));
    }
  };
  for (int round = 0; round < std::max(1, options.refinement_rounds); ++round) {
    pattern_rotations();
    if (options.refinement_rounds == 0) break;
    for (int c = 0; c < nc; ++c) {
      if (c == root) continue;
      std::vector<Eigen::Quaterniond> qs;
      for (std::size_t k = 0; k < cameras[c].views.size(); ++k) {
        qs.push_back(*R_root_pattern[cameras[c].views[k]] * cameras[c].T_cam_pattern[k].rotation.conjugate());
      }
      T_root_cam[c].rotation = RobustMean(qs, "the views of " + CameraName(data, c));
    }
  }
  pattern_rotations();
  // Translations: unknowns t_root_cam (cameras other than the root) then t_root_pattern (views seen).
  std::vector<int> cam_var(nc, -1), view_var(nv, -1);
  int n_vars = 0;
  for (int c = 0; c < nc; ++c) {
    if (c != root) cam_var[c] = n_vars++;
  }
  for (int v = 0; v < nv; ++v) {
    if (!seen_by[v].empty()) view_var[v] = n_vars++;
  }
  std::vector<Eigen::Triplet<double>> triplets;
  std::vector<Eigen::Vector3d> rhs;
  for (int v = 0; v < nv; ++v) {
    for (const auto& [c, k] : seen_by[v]) {
      const int row = static_cast<int>(rhs.size());
      triplets.emplace_back(row, view_var[v], 1.0);
      if (cam_var[c] >= 0) triplets.emplace_back(row, cam_var[c], -1.0);
      rhs.push_back(T_root_cam[c].rotation * cameras[c].T_cam_pattern[k].translation);
    }
  }
  Eigen::SparseMatrix<double> A(static_cast<int>(rhs.size()), n_vars);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::MatrixXd B(rhs.size(), 3);
  for (std::size_t r = 0; r < rhs.size(); ++r) B.row(r) = rhs[r].transpose();
  const Eigen::SparseMatrix<double> AtA = A.transpose() * A;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(AtA);
  if (ldlt.info() != Eigen::Success) throw InputError("initialisation: the camera translations are not determined");
  const Eigen::MatrixXd X = ldlt.solve(Eigen::MatrixXd(A.transpose() * B));
  if (!X.allFinite()) throw InputError("initialisation: non-finite camera translations");
  for (int c = 0; c < nc; ++c)
    T_root_cam[c].translation = c == root ? Eigen::Vector3d::Zero() : Eigen::Vector3d(X.row(cam_var[c]));
  if (!T_root_cam[root].rotation.coeffs().allFinite()) throw InputError("initialisation: non-finite root rotation");
  T_root_cam[root] = Rigid3d::Identity();
  for (int v = 0; v < nv; ++v) {
    if (view_var[v] >= 0) t_root_pattern[v] = X.row(view_var[v]).transpose();
  }

  // World frame.
  Rigid3d T_world_root = Rigid3d::Identity();
  if (data.world_reference) {
    const int w = data.world_reference->view;
    T_world_root = data.world_reference->T_world_pattern * Rigid3d(*R_root_pattern[w], t_root_pattern[w]).Inverse();
  }
  estimate->intrinsics.resize(nc);
  estimate->T_world_cam.assign(nc, Rigid3d::Identity());
  estimate->T_world_pattern.assign(nv, std::nullopt);
  for (int c = 0; c < nc; ++c) {
    estimate->T_world_cam[c] = T_world_root * T_root_cam[c];
    if (!Finite(estimate->T_world_cam[c]))
      throw InputError("initialisation: non-finite pose of " + CameraName(data, c));
  }
  for (int v = 0; v < nv; ++v) {
    if (!R_root_pattern[v]) continue;
    const Rigid3d T = T_world_root * Rigid3d(*R_root_pattern[v], t_root_pattern[v]);
    if (!Finite(T)) throw InputError("initialisation: non-finite pose of " + ViewName(data, v));
    estimate->T_world_pattern[v] = T;
  }
}

}  // namespace lightcap::calib
