// First estimate of every camera pose and pattern pose from per-camera pattern poses: co-visibility graph, strongest
// spanning tree, robust rotation averaging, translations by linear least squares.
//
// 1. Graph: cameras are nodes; two cameras are joined by an edge weighted by the points they saw in common views
//    (Σ over shared views of the smaller point count). The maximum spanning tree (Prim) from the root camera keeps
//    the strongest links; a camera outside the root's component is an InputError naming it.
// 2. Chaining: along each tree edge parent → child the relative pose T_parent_child is estimated from every shared
//    view (T_parent_pattern · T_child_pattern⁻¹): rotation by RobustAverageRotations (geodesic L1 mean), translation
//    by the component-wise median; composed from the root.
// 3. Refinement, a few rounds: each pattern rotation is the robust mean over the cameras that saw it, each camera
//    rotation the robust mean over its views (root held); then all translations at once by linear least squares on
//    t_root_pattern(v) − t_root_cam(c) = R_root_cam(c)·t_cam_pattern(c, v) for every observation (root at 0).
// 4. World frame: the world reference view's pose is moved to the requested T_world_pattern; without one, the root
//    is camera 0 and is the world.
// Every intermediate is checked for finiteness; a non-finite value is reported, never passed on.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/geometry/rigid3.h"
#include "host/calib/calibration_data.h"

namespace lightcap::calib {

// One camera's pattern poses from its own initialisation (intrinsics_init.h).
struct CameraViews {
  std::vector<int> views;              // view indices
  std::vector<Rigid3d> T_cam_pattern;  // same length
  std::vector<int> num_points;         // points per view (edge weights)
};

struct ExtrinsicsInitOptions {
  int refinement_rounds = 3;
  bool Check(std::string* why) const;
};

struct ExtrinsicsInitReport {
  int root_camera = 0;
  // Tree edges (parent, child) and their weights (shared points), in the order they were added.
  std::vector<std::pair<int, int>> tree_edges;
  std::vector<int> tree_weights;
  // Views seen by exactly one camera: they still constrain that camera's intrinsics, not the poses between cameras.
  std::vector<int> single_camera_views;
  // Largest residual (radians / metres) of the relative rotations and translations along the tree edges.
  double max_edge_rotation_spread_rad = 0;
};

// Estimates T_world_cam for every camera and T_world_pattern for every view seen by a camera (nullopt for the
// others). Throws InputError when a camera has no initialised view ("camera 'cam_5' never sees the pattern") or
// is not connected to the root through shared views (naming it and, when every view of it is seen by it alone,
// saying so). `cameras` has one entry per camera of `data`.
void InitializeExtrinsics(const CalibrationData& data, const std::vector<CameraViews>& cameras,
                          const ExtrinsicsInitOptions& options, CalibrationEstimate* estimate,
                          ExtrinsicsInitReport* report);

}  // namespace lightcap::calib
