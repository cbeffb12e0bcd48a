// Radiometric calibration of the probe lens: see radiometric.h.
#include "host/lights/radiometric.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/session/yaml_fields.h"

namespace lightcap::lights {
namespace {

constexpr int kMinSamples = 6;
// Below this span of θ the curvature αθ² is not separable from the intensity (at 30° it is 0.27·α relative).
constexpr double kMinThetaSpanRad = 30.0 * std::numbers::pi / 180.0;

std::string Degrees(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f°", rad * 180.0 / std::numbers::pi);
  return buf;
}

}  // namespace

std::vector<RadiometricSample> CollectRadiometricSamples(const std::vector<BlobRay>& rays,
                                                         const std::vector<ProbeView>& views,
                                                         const Eigen::Vector3d& lamp_position_m,
                                                         const RadiometricOptions& options, int* num_saturated) {
  std::vector<int> best(views.size(), -1);
  std::vector<double> best_angle(views.size(), std::numeric_limits<double>::infinity());
  for (int r = 0; r < static_cast<int>(rays.size()); ++r) {
    const BlobRay& ray = rays[r];
    if (ray.view < 0 || ray.view >= static_cast<int>(views.size())) continue;
    const Eigen::Vector3d to_lamp = lamp_position_m - ray.origin;
    if (!(to_lamp.norm() > 1e-6)) continue;
    const double angle = std::acos(std::clamp(ray.direction.dot(to_lamp.normalized()), -1.0, 1.0));
    if (angle <= options.max_angle_to_lamp_rad && angle < best_angle[ray.view]) {
      best_angle[ray.view] = angle;
      best[ray.view] = r;
    }
  }
  std::vector<RadiometricSample> samples;
  int saturated = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (best[v] < 0) continue;
    const BlobRay& ray = rays[best[v]];
    if (ray.saturated) {
      ++saturated;
      continue;
    }
    RadiometricSample s;
    s.probe_index = ray.probe_index;
    s.theta_rad = ray.theta_rad;
    s.distance_m = (lamp_position_m - ray.origin).norm();
    s.brightness_sum = ray.brightness_sum;
    s.angle_to_lamp_rad = best_angle[v];
    samples.push_back(s);
  }
  if (num_saturated) *num_saturated = saturated;
  return samples;
}

RadiometricFit FitRadiometricAlpha(const std::vector<RadiometricSample>& samples, double brightness_sigma_rel) {
  RadiometricFit fit;
  fit.samples = samples;
  const int n = static_cast<int>(samples.size());
  if (!(brightness_sigma_rel > 0) || !std::isfinite(brightness_sigma_rel)) {
    fit.problem = "brightness sigma must be finite and > 0";
    return fit;
  }
  if (n < kMinSamples) {
    fit.problem = std::to_string(n) + " samples of the lamp, need " + std::to_string(kMinSamples);
    return fit;
  }
  fit.theta_min_rad = std::numeric_limits<double>::infinity();
  fit.theta_max_rad = 0;
  for (const RadiometricSample& s : samples) {
    if (!std::isfinite(s.theta_rad) || !std::isfinite(s.distance_m) || !(s.brightness_sum > 0) ||
        !std::isfinite(s.brightness_sum)) {
      fit.problem = "probe " + std::to_string(s.probe_index) + ": sample not finite or brightness not > 0";
      return fit;
    }
    fit.theta_min_rad = std::min(fit.theta_min_rad, s.theta_rad);
    fit.theta_max_rad = std::max(fit.theta_max_rad, s.theta_rad);
  }
  if (fit.theta_max_rad - fit.theta_min_rad < kMinThetaSpanRad) {
    fit.problem = "the lamp's blobs span θ " + Degrees(fit.theta_min_rad) + "–" + Degrees(fit.theta_max_rad) +
                  ", need " + Degrees(kMinThetaSpanRad) + " or more (turn the probe further)";
    return fit;
  }
  // y = I + β·θ²: linear in (I, β). Weights 1/σ², σ = σ_rel·model (the noise is relative), from the previous
  // round's model (equal weights first).
  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd y(n), model = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) {
    A(i, 0) = 1.0;
    A(i, 1) = samples[i].theta_rad * samples[i].theta_rad;
    y(i) = samples[i].brightness_sum * samples[i].distance_m * samples[i].distance_m;
  }
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  Eigen::Matrix2d N = Eigen::Matrix2d::Identity();
  for (int round = 0; round < 3; ++round) {
    Eigen::VectorXd w(n);
    for (int i = 0; i < n; ++i) {
      const double sigma = brightness_sigma_rel * (round == 0 ? y.mean() : model(i));
      w(i) = 1.0 / (sigma * sigma);
    }
    N = A.transpose() * w.asDiagonal() * A;
    x = N.ldlt().solve(A.transpose() * w.asDiagonal() * y);
    if (!x.allFinite() || !(x(0) > 0)) {
      fit.problem = "the fit gives no positive intensity on the axis";
      return fit;
    }
    model = A * x;
    if (!(model.minCoeff() > 0)) {
      fit.problem = "the fit's C(θ) reaches 0 within the samples' θ (α ≤ −1/θ²): not the lens model";
      return fit;
    }
  }
  const Eigen::Matrix2d cov = N.inverse();
  const double I = x(0), beta = x(1);
  const Eigen::RowVector2d dalpha(-beta / (I * I), 1.0 / I);
  fit.intensity = I;
  fit.intensity_sigma = std::sqrt(std::max(0.0, cov(0, 0)));
  fit.alpha = beta / I;
  fit.alpha_sigma = std::sqrt(std::max(0.0, double(dalpha * cov * dalpha.transpose())));
  fit.dof = n - 2;
  fit.chi2 = 0;
  for (int i = 0; i < n; ++i) {
    const double r = (y(i) - model(i)) / model(i);
    fit.residual_rel.push_back(r);
    fit.chi2 += (r / brightness_sigma_rel) * (r / brightness_sigma_rel);
  }
  if (!std::isfinite(fit.alpha) || !std::isfinite(fit.alpha_sigma) || !std::isfinite(fit.chi2)) {
    fit.problem = "the fit is not finite";
    return fit;
  }
  fit.ok = true;
  return fit;
}

void WriteRadiometricFile(const RadiometricFit& fit, const std::string& camera_id,
                          const std::filesystem::path& path) {
  using session::YamlNumber;
  if (!fit.ok) throw InputError(path.string() + ": the radiometric fit failed (" + fit.problem + "), not written");
  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::string y;
  y += "# lightcap radiometric calibration of the probe lens; format: docs/formats.md, \"Radiometric calibration\".\n";
  y += "# C(theta) = alpha * theta^2 + 1, theta the blob's zenith angle in radians (DESIGN 2.4).\n";
  y += "format: " + std::string(kRadiometricFormat) + "\n";
  y += "camera_id: " + session::YamlQuoted(camera_id) + "\n";
  y += "alpha: " + YamlNumber(fit.alpha) + "\n";
  y += "alpha_sigma: " + YamlNumber(fit.alpha_sigma) + "\n";
  y += "intensity: " + YamlNumber(fit.intensity) + "\n";
  y += "intensity_sigma: " + YamlNumber(fit.intensity_sigma) + "\n";
  y += "theta_range_deg: [" + YamlNumber(fit.theta_min_rad * kDeg) + ", " + YamlNumber(fit.theta_max_rad * kDeg) +
       "]\n";
  y += "chi2: " + YamlNumber(fit.chi2) + "\n";
  y += "dof: " + std::to_string(fit.dof) + "\n";
  y += "samples:\n";
  for (std::size_t i = 0; i < fit.samples.size(); ++i) {
    const RadiometricSample& s = fit.samples[i];
    y += "  - {probe_index: " + std::to_string(s.probe_index) + ", theta_deg: " + YamlNumber(s.theta_rad * kDeg) +
         ", distance_m: " + YamlNumber(s.distance_m) + ", brightness_sum: " + YamlNumber(s.brightness_sum) +
         ", residual_rel: " + YamlNumber(fit.residual_rel[i]) + "}\n";
  }
  WriteTextFileAtomically(path, y);
}

RadiometricAlpha ReadRadiometricFile(const std::filesystem::path& path) {
  const YamlDocument doc = YamlDocument::FromFile(path);
  const YamlNode root = doc.Root();
  session::CheckFormat(root, kRadiometricFormat);
  root.CheckKeys({"format", "camera_id", "alpha", "alpha_sigma", "intensity", "intensity_sigma", "theta_range_deg",
                  "chi2", "dof", "samples"});
  RadiometricAlpha a;
  a.camera_id = root.Required("camera_id").AsNonEmptyString();
  a.alpha = root.Required("alpha").AsDouble();
  const YamlNode sigma = root.Required("alpha_sigma");
  a.alpha_sigma = sigma.AsDouble();
  if (a.alpha_sigma < 0) sigma.Fail("must be ≥ 0");
  return a;
}

}  // namespace lightcap::lights
