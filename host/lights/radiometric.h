// Radiometric calibration of the probe lens (DESIGN §2.4, docs/lights.md "Radiometric calibration"): a blob's
// brightness B depends on where it falls on the sensor, C(θ) = α·θ² + 1 with θ its zenith angle in the fisheye
// camera. α is fitted once per camera and lens from one lamp at a known position seen at many θ, each sample
// normalised by its distance²: y = B·d² = I·C(θ), I the lamp's (constant) intensity towards the probe.
//
//   const std::vector<RadiometricSample> s = CollectRadiometricSamples(rays, views, lamp_position_m, {});
//   const RadiometricFit fit = FitRadiometricAlpha(s, /*brightness_sigma_rel=*/0.01);
//   if (fit.ok) WriteRadiometricFile(fit, "probe", "out/radiometric.yaml");
//
// The lamp's intensity towards the probe must be the same in every capture: the probe turns about its own centre
// (a pan-tilt head) so the lamp sees it from one direction. Units: radians, metres; B in the image's linear units.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "host/lights/probe_rays.h"

namespace lightcap::lights {

inline constexpr std::string_view kRadiometricFormat = "lightcap.radiometric/1";
inline constexpr const char* kRadiometricFile = "radiometric.yaml";

// One capture's blob of the lamp.
struct RadiometricSample {
  int probe_index = 0;
  double theta_rad = 0;        // zenith angle of the blob in the probe camera
  double distance_m = 0;       // ‖lamp − probe centre‖
  double brightness_sum = 0;   // B
  double angle_to_lamp_rad = 0;  // between the blob's ray and the direction to the lamp (the association's residual)
};

struct RadiometricOptions {
  // A blob is the lamp's when its ray passes within this angle of the lamp (radians): covers the probe pose's
  // rotation error (0.05° registered) and the centroid noise, far below the angle between two lamps.
  double max_angle_to_lamp_rad = 0.5 * 3.14159265358979323846 / 180.0;
};

// Per probe view, the unsaturated blob whose ray is nearest the lamp at `lamp_position_m` (within the gate), in
// view order. Probes with no such blob give no sample; *num_saturated (if set) counts lamp blobs that were saturated
// (B a lower bound: left out).
std::vector<RadiometricSample> CollectRadiometricSamples(const std::vector<BlobRay>& rays,
                                                         const std::vector<ProbeView>& views,
                                                         const Eigen::Vector3d& lamp_position_m,
                                                         const RadiometricOptions& options,
                                                         int* num_saturated = nullptr);

struct RadiometricFit {
  bool ok = false;
  std::string problem;  // one line when !ok: "5 samples, need 6", "θ spans 8.0°, need 30° or more", ...
  double alpha = 0;            // 1/rad²
  double alpha_sigma = 0;      // 1/rad²
  double intensity = 0;        // I: B·d² on the lens axis (θ = 0), linear·m²
  double intensity_sigma = 0;  // σ of I
  double chi2 = 0;             // Σ ((I·C(θ) − y)/σ_y)², σ_y = σ_rel·I·C(θ)
  int dof = 0;                 // samples − 2
  double theta_min_rad = 0, theta_max_rad = 0;
  std::vector<RadiometricSample> samples;
  std::vector<double> residual_rel;  // per sample: (y − I·C(θ)) / (I·C(θ))
};

// Weighted least squares of y = I + β·θ² (β = I·α) with σ_y = brightness_sigma_rel · the model (two reweightings
// from equal weights); covariance of (I, β) from the normal equations, α and its σ by first-order propagation. Needs
// ≥ 6 samples over ≥ 30° of θ (else !ok with the problem); never a NaN.
RadiometricFit FitRadiometricAlpha(const std::vector<RadiometricSample>& samples, double brightness_sigma_rel);

// out/radiometric.yaml (docs/formats.md "Radiometric calibration"), written atomically; `fit.ok` required.
void WriteRadiometricFile(const RadiometricFit& fit, const std::string& camera_id,
                          const std::filesystem::path& path);

// α and its σ as read back; InputError "file:line: field: problem" for a malformed file.
struct RadiometricAlpha {
  std::string camera_id;
  double alpha = 0;
  double alpha_sigma = 0;
};
RadiometricAlpha ReadRadiometricFile(const std::filesystem::path& path);

}  // namespace lightcap::lights
