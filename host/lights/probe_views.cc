// Reading the probe poses of a session: probe_poses.yaml or the simulator's truth.
#include "host/lights/probe_views.h"

#include <Eigen/Eigenvalues>

#include <cmath>

#include "common/io/yaml_reader.h"
#include "common/session/yaml_fields.h"
#include "common/studio/studio_yaml_nodes.h"

namespace lightcap::lights {

ProbeViewList ReadProbePosesFile(const std::filesystem::path& path) {
  const YamlDocument doc = YamlDocument::FromFile(path);
  const YamlNode root = doc.Root();
  root.CheckKeys({"format", "calibration", "T_rig_cam", "T_rig_cam_source", "num_registered", "num_failed", "probes"});
  session::CheckFormat(root, "lightcap.probe_poses/1");
  ProbeViewList out;
  if (const std::optional<YamlNode> t = root.Optional("T_rig_cam")) out.T_rig_cam = ParsePoseNode(*t);
  out.T_rig_cam_source = root.OptionalString("T_rig_cam_source", "");
  for (const YamlNode& p : root.Required("probes").Elements()) {
    p.CheckKeys({"index", "capture_timestamp_ns", "status", "problem", "motion_mm", "T_world_cam", "T_world_rig",
                 "pose_sigma", "covariance", "sigma_deg", "sigma_mm", "rms_px", "frames", "cameras", "markers",
                 "rejected"});
    const int index = p.Required("index").AsIntInRange(0, 100000000);
    const bool registered = p.Required("status").AsChoice({"registered", "failed"}) == 0;
    if (!registered) {
      out.failed.push_back("probe " + std::to_string(index) + ": " + p.OptionalString("problem", "failed"));
      continue;
    }
    ProbeView v;
    v.probe_index = index;
    v.T_world_cam = ParsePoseNode(p.Required("T_world_cam"));
    if (const std::optional<YamlNode> r = p.Optional("T_world_rig")) v.T_world_rig = ParsePoseNode(*r);
    const YamlNode cov_node = p.Required("covariance");
    const std::vector<double> c = cov_node.AsDoubles(36);
    for (int i = 0; i < 36; ++i) v.covariance(i / 6, i % 6) = c[i];
    // Symmetric up to the file's rounding (10 significant digits), relative to the entries' own scale.
    for (int i = 0; i < 6; ++i)
      for (int j = i + 1; j < 6; ++j) {
        const double scale = std::sqrt(std::abs(v.covariance(i, i) * v.covariance(j, j)));
        if (std::abs(v.covariance(i, j) - v.covariance(j, i)) > 1e-8 * scale + 1e-300) cov_node.Fail("not symmetric");
      }
    v.covariance = 0.5 * (v.covariance + v.covariance.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(v.covariance);
    if (es.eigenvalues().minCoeff() < -1e-9 * (1.0 + es.eigenvalues().maxCoeff()))
      cov_node.Fail("not positive semi-definite");
    out.views.push_back(v);
  }
  return out;
}

ProbeViewList ProbeViewsFromTruth(const session::Truth& truth) {
  ProbeViewList out;
  out.T_rig_cam = truth.T_rig_cam;
  for (const session::TruthProbe& p : truth.probes) {
    ProbeView v;
    v.probe_index = p.index;
    v.T_world_cam = p.T_world_probe;
    v.T_world_rig = p.T_world_rig;
    out.views.push_back(v);
  }
  return out;
}

}  // namespace lightcap::lights
