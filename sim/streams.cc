// Named random streams: FNV-1a of the name selects the xoshiro256** stream.
#include "sim/streams.h"

namespace lightcap::sim {

Rng StreamRng(uint64_t seed, std::string_view name) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a 64: stable across compilers and runs (std::hash is not)
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return Rng::ForStream(seed, h);
}

}  // namespace lightcap::sim
