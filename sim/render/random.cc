// SplitMix64 seeding, xoshiro256** streams and the ziggurat normal sampler of random.h.
#include "sim/render/random.h"

#include <cmath>

namespace lightcap::sim {
namespace {

// Doornik (2005), "An Improved Ziggurat Method to Generate Normal Random Samples": 128 layers of equal area
// V under the unnormalised density f(x) = exp(−x²/2); R is the start of the tail.
constexpr int kZigLayers = 128;
constexpr double kZigR = 3.442619855899;
constexpr double kZigV = 9.91256303526217e-3;

random_internal::Ziggurat MakeZiggurat() {
  random_internal::Ziggurat z;
  double f = std::exp(-0.5 * kZigR * kZigR);
  z.x[0] = kZigV / f;
  z.x[1] = kZigR;
  z.x[kZigLayers] = 0.0;
  for (int i = 2; i < kZigLayers; ++i) {
    z.x[i] = std::sqrt(-2.0 * std::log(kZigV / z.x[i - 1] + f));
    f = std::exp(-0.5 * z.x[i] * z.x[i]);
  }
  for (int i = 0; i < kZigLayers; ++i) z.r[i] = z.x[i + 1] / z.x[i];
  return z;
}

}  // namespace

namespace random_internal {
const Ziggurat kZiggurat = MakeZiggurat();
}  // namespace random_internal

uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Rng::Rng(uint64_t seed) {
  uint64_t sm = seed;
  for (uint64_t& s : s_) s = SplitMix64(&sm);
  if ((s_[0] | s_[1] | s_[2] | s_[3]) == 0) s_[0] = 1;  // impossible from SplitMix64, kept as the invariant
}

Rng Rng::ForStream(uint64_t seed, uint64_t stream) {
  uint64_t sm = seed;
  const uint64_t family = SplitMix64(&sm);
  uint64_t mixed = family ^ (stream * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
  Rng rng;
  for (uint64_t& s : rng.s_) s = SplitMix64(&mixed);
  if ((rng.s_[0] | rng.s_[1] | rng.s_[2] | rng.s_[3]) == 0) rng.s_[0] = 1;
  return rng;
}

double Rng::NormalSlow(int layer, double u) {
  const random_internal::Ziggurat& t = random_internal::kZiggurat;
  int i = layer;
  while (true) {
    if (i == 0) {
      // The tail beyond R (Marsaglia 1964): x = −ln(U1)/R, accepted when −2·ln(U2) ≥ x².
      double x, y;
      do {
        x = std::log(1.0 - Uniform()) / kZigR;  // 1 − U in (0, 1]: log finite
        y = std::log(1.0 - Uniform());
      } while (-2.0 * y < x * x);
      return u < 0 ? x - kZigR : kZigR - x;
    }
    const double x = u * t.x[i];
    const double f0 = std::exp(-0.5 * (t.x[i] * t.x[i] - x * x));
    const double f1 = std::exp(-0.5 * (t.x[i + 1] * t.x[i + 1] - x * x));
    if (f1 + Uniform() * (f0 - f1) < 1.0) return x;
    // Rejected: a fresh draw, as Normal() would make it.
    const uint64_t bits = NextU64();
    i = static_cast<int>(bits & (kZigLayers - 1));
    u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;
    if (std::abs(u) < t.r[i]) return u * t.x[i];
  }
}

}  // namespace lightcap::sim
