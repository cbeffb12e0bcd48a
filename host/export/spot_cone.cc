// Spot-cone fit of a quadratic fall-off (docs/exports.md "Cone fit").
#include "host/export/spot_cone.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace lightcap::exporter {
namespace {

constexpr double kHalfPi = std::numbers::pi / 2;
constexpr int kSamples = 720;  // midpoint rule over [0, 90°]: 0.125° steps

// The integrand's samples over [0, upper] (midpoint rule): cos φ, sin φ·h and f(φ).
struct Samples {
  double cos_phi[kSamples], weight[kSamples], f[kSamples];
  Samples(double cutoff, double upper) {
    const double h = upper / kSamples;
    for (int k = 0; k < kSamples; ++k) {
      const double phi = (k + 0.5) * h;
      cos_phi[k] = std::cos(phi);
      weight[k] = std::sin(phi) * h;
      f[k] = QuadraticFalloff(phi, cutoff);
    }
  }
  // ∫ (a − f)² sin φ dφ.
  double Cost(double inner, double outer) const {
    const double cos_outer = std::cos(outer);
    const double scale = 1.0 / std::max(1e-3, std::cos(inner) - cos_outer);
    double sum = 0.0;
    for (int k = 0; k < kSamples; ++k) {
      const double a = std::clamp((cos_phi[k] - cos_outer) * scale, 0.0, 1.0);
      const double d = a * a - f[k];
      sum += d * d * weight[k];
    }
    return sum;
  }
  double TotalWeight() const {
    double w = 0.0;
    for (const double x : weight) w += x;
    return w;
  }
};

}  // namespace

double QuadraticFalloff(double phi_rad, double cutoff_rad) {
  if (phi_rad >= cutoff_rad) return 0.0;
  const double r = phi_rad / cutoff_rad;
  return 1.0 - r * r;
}

double GltfSpotAttenuation(double phi_rad, double inner_rad, double outer_rad) {
  const double scale = 1.0 / std::max(1e-3, std::cos(inner_rad) - std::cos(outer_rad));
  const double a = std::clamp((std::cos(phi_rad) - std::cos(outer_rad)) * scale, 0.0, 1.0);
  return a * a;
}

SpotCone FitSpotCone(double cutoff_rad) {
  if (!(cutoff_rad > 0) || !std::isfinite(cutoff_rad)) throw std::invalid_argument("FitSpotCone: cut-off must be > 0");
  const double deg = std::numbers::pi / 180.0;
  const Samples samples(cutoff_rad, kHalfPi);
  SpotCone best;
  double best_cost = INFINITY;
  const auto consider = [&](double inner, double outer) {
    if (!(inner >= 0 && inner < outer && outer <= kHalfPi)) return;
    const double c = samples.Cost(inner, outer);
    if (c < best_cost) {
      best_cost = c;
      best.inner_rad = inner;
      best.outer_rad = outer;
    }
  };
  for (double outer = 1.0 * deg; outer <= kHalfPi + 1e-12; outer += 1.0 * deg)
    for (double inner = 0.0; inner < outer; inner += 1.0 * deg) consider(inner, std::min(outer, kHalfPi));
  for (double step = 0.5 * deg; step >= 0.005 * deg; step /= 2) {
    bool moved = true;
    while (moved) {
      const double i0 = best.inner_rad, o0 = best.outer_rad;
      for (const double di : {-step, 0.0, step})
        for (const double dout : {-step, 0.0, step}) consider(std::max(0.0, i0 + di), std::min(kHalfPi, o0 + dout));
      moved = best.inner_rad != i0 || best.outer_rad != o0;
    }
  }
  const Samples lit(cutoff_rad, std::min(kHalfPi, std::max(best.outer_rad, cutoff_rad)));
  best.rms = std::sqrt(lit.Cost(best.inner_rad, best.outer_rad) / lit.TotalWeight());
  return best;
}

}  // namespace lightcap::exporter
