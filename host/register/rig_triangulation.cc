// Registration step 5 (docs/registration.md "Method"): each assigned marker triangulated from the rays of every
// camera that sees it (linear, then Gauss–Newton on the collapsed observations' reprojection error), the outliers
// of the camera that misses it most rejected per round.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>

#include "host/register/rig_geometry.h"
#include "host/register/rig_stages.h"

namespace lightcap::reg {
namespace {

// One marker: up to 8 rounds, each rejecting the outliers of the one camera that misses the point most, then
// triangulating again (a camera whose detections are off — a merged or occluded blob — pulls the point, and the
// other cameras' detections would miss it with it).
void TriangulateMarker(int m, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                       const std::vector<MarkerObservation>& obs, const RegistrationOptions& options, Association* a,
                       RigPoseEstimate* e) {
  std::vector<Prep>& preps = a->preps;
  for (int round = 0; round < 8; ++round) {
    // Per camera: its detections of the marker (one track, still), their mean ray and collapsed observation.
    std::map<int, std::vector<int>> preps_of_cam;
    for (int pi : a->preps_of_marker[m])
      if (!preps[pi].rejected) preps_of_cam[preps[pi].cam].push_back(pi);
    std::vector<Eigen::Vector3d> os, ds;
    std::vector<std::pair<int, MarkerObservation>> collapsed;  // (camera, MeanObservation)
    for (const auto& [cam, pis] : preps_of_cam) {
      os.push_back(blocks.centre[cam]);
      ds.push_back(a->tracks[preps[pis.front()].track].dir);
      std::vector<int> dets;
      for (int pi : pis) dets.push_back(preps[pi].obs);
      collapsed.emplace_back(cam, MeanObservation(obs, dets));
    }
    Eigen::Vector3d X;
    if (preps_of_cam.size() < 2 || !IntersectRays(os, ds, &X)) break;
    RefinePoint(collapsed, cams, blocks.pose, &X);
    // Detections whose ray misses the marker by more than outlier_sigma σ (in the image), of the worst camera.
    std::map<int, double> miss_of_prep;
    int worst_cam = -1;
    double worst = options.outlier_sigma;
    for (const auto& [cam, pis] : preps_of_cam) {
      const auto uv = Project(cams[cam].intrinsics, cams[cam].T_world_cam.Inverse() * X);
      for (int pi : pis) {
        const MarkerObservation& o = obs[preps[pi].obs];
        const double k = uv ? (*uv - o.uv_px).norm() / o.sigma_px : std::numeric_limits<double>::infinity();
        miss_of_prep[pi] = k;
        if (k > worst) worst = k, worst_cam = cam;
      }
    }
    e->marker_world[m] = X;
    e->marker_found[m] = true;
    if (worst_cam < 0) break;
    for (int pi : preps_of_cam[worst_cam]) {
      if (miss_of_prep[pi] <= options.outlier_sigma) continue;
      char buf[48];
      std::snprintf(buf, sizeof(buf), "outlier %.1fσ", std::min(miss_of_prep[pi], 1e6));
      e->rejected.push_back({preps[pi].obs, buf});
      preps[pi].rejected = true;
    }
  }
}

}  // namespace

std::string TriangulateMarkers(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                               const std::vector<MarkerObservation>& obs, const RegistrationOptions& options,
                               Association* a, RigPoseEstimate* e) {
  const int num_markers = static_cast<int>(rig.markers.size());
  std::vector<Eigen::Vector3d> src;
  for (int m = 0; m < num_markers; ++m) {
    if (a->preps_of_marker[m].empty()) continue;
    TriangulateMarker(m, cams, blocks, obs, options, a, e);
    if (e->marker_found[m]) src.push_back(rig.markers[m].position_rig_m);
  }
  if (src.size() < 3 || LineDeviation(src) <= kCollinear_m) {
    std::string list;
    for (int m = 0; m < num_markers; ++m)
      if (e->marker_found[m]) list += (list.empty() ? "" : ", ") + rig.markers[m].id;
    return std::to_string(src.size()) + " of " + std::to_string(num_markers) + " markers found, need 3 not " +
           "collinear" + (list.empty() ? "" : ": " + list);
  }
  return "";
}

}  // namespace lightcap::reg
