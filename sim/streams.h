// Named random streams of the simulator: one independent generator per purpose (and per camera or unit).
#pragma once

#include <cstdint>
#include <string_view>

#include "sim/render/random.h"

namespace lightcap::sim {

// The generator of stream `name` ("noise/pattern/w3", "generate/views", …) for `seed`: Rng::ForStream(seed,
// FNV-1a-64(name)). Streams are keyed by name, not by creation order, so adding a camera changes nothing of the
// others' noise; the same (seed, name) always gives the same sequence (xoshiro256**, ziggurat normals: no
// implementation-defined std:: distributions).
Rng StreamRng(uint64_t seed, std::string_view name);

// Convenience draws on an Rng.
inline double UniformIn(Rng& rng, double lo, double hi) { return lo + (hi - lo) * rng.Uniform(); }
inline bool Bernoulli(Rng& rng, double p) { return p > 0.0 && rng.Uniform() < p; }

}  // namespace lightcap::sim
