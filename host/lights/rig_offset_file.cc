// out/rig_offset.yaml: the refined (or kept) T_rig_cam with its covariance and observability.
#include "host/lights/rig_offset_file.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <vector>

#include "common/io/text_file.h"

namespace lightcap::lights {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string List(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

std::string Pose(const Rigid3d& T) {
  const Eigen::Quaterniond q = T.rotation.w() < 0 ? Eigen::Quaterniond(-T.rotation.coeffs()) : T.rotation;
  char buf[256];
  std::snprintf(buf, sizeof buf, "{rotation_wxyz: [%.17g, %.17g, %.17g, %.17g], translation_m: [%.17g, %.17g, %.17g]}",
                q.w(), q.x(), q.y(), q.z(), T.translation.x(), T.translation.y(), T.translation.z());
  return buf;
}

// σ per axis of a tangent covariance: degrees for ω, metres for υ.
std::vector<double> SigmaDegM(const Matrix6d& c) {
  std::vector<double> s(6);
  for (int i = 0; i < 6; ++i) s[i] = std::sqrt(std::max(0.0, c(i, i))) * (i < 3 ? kRadToDeg : 1.0);
  return s;
}

std::string Quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string RigOffsetYaml(const RigOffsetResult& r, const RigOffsetPrior& prior) {
  std::ostringstream y;
  y << "format: " << kRigOffsetFormat << "\n";
  y << "status: " << (r.refined ? "refined" : "kept") << "\n";
  y << "reason: " << Quote(r.refined ? "" : r.reason) << "\n";
  y << "T_rig_cam: " << Pose(r.T_rig_cam) << "\n";
  y << "pose_sigma: " << List(SigmaDegM(r.covariance)) << "   # deg (camera frame), m (rig frame)\n";
  std::vector<double> cov(36);
  for (int i = 0; i < 36; ++i) cov[i] = r.covariance(i / 6, i % 6);
  y << "covariance: " << List(cov) << "\n";
  y << "increment: "
    << List({r.increment(0) * kRadToDeg, r.increment(1) * kRadToDeg, r.increment(2) * kRadToDeg, r.increment(3),
             r.increment(4), r.increment(5)})
    << "\n";
  y << "prior:\n";
  y << "  source: " << Quote(prior.source) << "\n";
  y << "  T_rig_cam: " << Pose(prior.T_rig_cam) << "\n";
  y << "  pose_sigma: " << List(SigmaDegM(prior.covariance)) << "\n";
  std::vector<double> sd(6);
  for (int i = 0; i < 6; ++i) sd[i] = r.sigma_data(i) * (i < 3 ? kRadToDeg : 1.0);
  y << "observability:\n";
  y << "  min_singular_value: " << Num(r.min_singular_value) << "\n";
  y << "  data_sigma: " << List(sd) << "\n";
  y << "num_lights: " << r.num_lights << "\n";
  y << "num_rays: " << r.num_rays << "\n";
  y << "ray_chi2: " << Num(r.chi2) << "\n";
  y << "ray_dof: " << r.dof << "\n";
  return y.str();
}

void WriteRigOffsetFile(const RigOffsetResult& r, const RigOffsetPrior& prior, const std::filesystem::path& path) {
  const std::string text = RigOffsetYaml(r, prior);
  if (!path.parent_path().empty()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
  }
  WriteTextFileAtomically(path, text);
}

}  // namespace lightcap::lights
