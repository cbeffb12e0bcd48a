// The closed-form spot cone (inner/outer angle) nearest to a light's quadratic fall-off (docs/exports.md).
#pragma once

namespace lightcap::exporter {

// I(φ)/k2 of lightcap's model: 1 − (φ/φ0)² for φ < φ0 = √(−k2/k1), 0 beyond (DESIGN §2.5).
double QuadraticFalloff(double phi_rad, double cutoff_rad);

// KHR_lights_punctual's reference attenuation: clamp((cos φ − cos o)/(cos i − cos o), 0, 1)² (the extension's
// README, "Inner and Outer Cone Angles"; the denominator is kept ≥ 1e-3 as there).
double GltfSpotAttenuation(double phi_rad, double inner_rad, double outer_rad);

struct SpotCone {
  double inner_rad = 0.0;
  double outer_rad = 0.0;
  // RMS of GltfSpotAttenuation − QuadraticFalloff over the lit cone (φ ≤ max(outer, cut-off)), solid-angle
  // weighted, relative to the peak.
  double rms = 0.0;
};

// The (inner, outer) with 0 ≤ inner < outer ≤ π/2 minimising ∫₀^{π/2} (a(φ) − f(φ))² sin φ dφ: a 1° grid,
// then a local pattern search down to 0.005° steps (≈ 10 ms). cutoff_rad > 0 (a cut-off past 90° is fitted over [0, 90°] only).
SpotCone FitSpotCone(double cutoff_rad);

}  // namespace lightcap::exporter
