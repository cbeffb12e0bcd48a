// Sensor noise of the rendered images: Gaussian read noise plus signal-dependent shot noise, seeded per row.
#pragma once

#include <cmath>
#include <cstdint>

#include "sim/render/random.h"

namespace lightcap::sim {

// Noise added to every pixel channel: value += sqrt(read_sigma² + shot_gain·max(signal, 0))·N(0, 1), with
// `signal` the noise-free value. Both fields are in the units of the image the noise is added to, which each
// renderer states: 8-bit DN of the delivered frame (RenderWitnessFrame), linear radiance (RenderProbeHdr),
// linear DN before the response curve (ExposeBracket). A default SensorNoise adds nothing and draws nothing.
//
// Determinism: image row y draws from Rng::ForStream(seed, y) channel by channel in memory order, so a seed
// gives identical bytes whatever the number of threads, and different seeds give independent noise.
struct SensorNoise {
  double read_sigma = 0.0;  // standard deviation of the signal-independent part, ≥ 0
  double shot_gain = 0.0;   // variance per unit of signal (Poisson: the inverse gain, units per electron), ≥ 0

  bool IsZero() const { return read_sigma == 0.0 && shot_gain == 0.0; }
  // Standard deviation at `signal` (noise-free value).
  double Sigma(double signal) const {
    return std::sqrt(read_sigma * read_sigma + shot_gain * (signal > 0 ? signal : 0.0));
  }
};

}  // namespace lightcap::sim
