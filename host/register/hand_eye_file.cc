// hand_eye.yaml as registration reads it (T_rig_cam, pose_sigma, covariance): apart from probe_registration.cc so
// that the reader builds without the registration's solver (lightcap::host_files, the fuzz targets).
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "common/io/yaml_reader.h"
#include "common/studio/studio_yaml_nodes.h"
#include "host/register/probe_registration.h"

namespace lightcap::reg {

RigCamPrior ReadHandEyeFile(const std::filesystem::path& path) {
  const YamlDocument doc = YamlDocument::FromFile(path);
  const YamlNode root = doc.Root();
  const std::string format = root.Required("format").AsString();
  if (format != kHandEyeFormat) {
    root.Required("format").Fail("expected '" + std::string(kHandEyeFormat) + "', got '" + format + "'");
  }
  RigCamPrior prior;
  prior.source = "hand_eye";
  prior.T_rig_cam = ParsePoseNode(root.Required("T_rig_cam"));
  const YamlNode sigma_node = root.Required("pose_sigma");
  const std::vector<double> sigma = sigma_node.AsDoubles(6);
  for (int i = 0; i < 6; ++i) {
    if (sigma[i] < 0) sigma_node.Fail("σs must be ≥ 0");
    prior.covariance(i, i) = sigma[i] * sigma[i];
  }
  if (const std::optional<YamlNode> cov = root.Optional("covariance")) {
    const std::vector<double> c = cov->AsDoubles(36);
    Eigen::Matrix<double, 6, 6> C;
    for (int i = 0; i < 36; ++i) C(i / 6, i % 6) = c[i];
    if (!(C - C.transpose()).isZero(1e-9 * std::max(1e-30, C.cwiseAbs().maxCoeff())))
      cov->Fail("the covariance is not symmetric");
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(C);
    if (es.eigenvalues()(0) < -1e-12 * std::max(1e-30, es.eigenvalues()(5)))
      cov->Fail("the covariance is not positive semi-definite");
    prior.covariance = 0.5 * (C + C.transpose());
  }
  return prior;
}

}  // namespace lightcap::reg
