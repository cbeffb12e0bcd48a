// Deterministic random numbers for the renderers: SplitMix64 seeding, xoshiro256** streams, ziggurat normals.
#pragma once

#include <cstdint>

namespace lightcap::sim {
namespace random_internal {
// Doornik's 128-layer ziggurat (random.cc): layer edges x[0..128] and the no-test fractions r[i] = x[i+1]/x[i].
struct Ziggurat {
  double x[129];
  double r[128];
};
extern const Ziggurat kZiggurat;
}  // namespace random_internal

// SplitMix64 (Steele, Lea & Flood 2014; Vigna's reference code): a 64-bit mixer used to seed streams.
// Each call advances *state by the golden-ratio increment and returns a well-mixed 64-bit value.
uint64_t SplitMix64(uint64_t* state);

// xoshiro256** 1.0 (Blackman & Vigna, 2018): a small, fast generator with 256 bits of state. Its output
// sequence is fixed by the algorithm, unlike std::normal_distribution's, so images rendered from one seed are
// byte-identical on every platform with IEEE doubles (the normals go through std::exp/std::log only in the
// ziggurat's rare slow paths, < 1.3 % of draws, which glibc evaluates correctly rounded).
//
// Streams: Rng::ForStream(seed, k) gives independent generators for k = 0, 1, 2, … (the renderers use one per
// image row), so the result does not depend on how rows are spread over threads.
class Rng {
 public:
  // State from SplitMix64 seeded with `seed` (never all-zero).
  explicit Rng(uint64_t seed);
  // Generator `stream` of the family `seed`: the state is seeded from SplitMix64(seed) mixed with the stream
  // index, so neighbouring streams share nothing.
  static Rng ForStream(uint64_t seed, uint64_t stream);

  // Next 64 random bits.
  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1), 53 bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Standard normal N(0, 1): the ziggurat method with 128 layers (Marsaglia & Tsang 2000, in Doornik's 2005
  // "ZIGNOR" form, which avoids the correlated-bits flaw of the original): one 64-bit draw for 98.8 % of the
  // samples, the exact Gaussian tail beyond R = 3.4426 by Marsaglia's exponential method.
  double Normal() {
    const uint64_t bits = NextU64();
    const int i = static_cast<int>(bits & 127);                                  // layer: the low 7 bits
    const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;  // the top 53 bits, in [−1, 1)
    const random_internal::Ziggurat& z = random_internal::kZiggurat;
    if ((u < 0 ? -u : u) < z.r[i]) return u * z.x[i];
    return NormalSlow(i, u);
  }

 private:
  // The base strip's tail and the wedges (1.2 % of the draws); draws afresh when the sample is rejected.
  double NormalSlow(int layer, double u);
  Rng() = default;
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4] = {0, 0, 0, 0};
};

}  // namespace lightcap::sim
