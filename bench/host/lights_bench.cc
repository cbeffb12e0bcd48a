// Light estimation over a grid of lamps × probes (synthetic scenes of host/lights/synthetic_lights.h: the default
// probe fisheye, probes looking up over the floor, 0.1 px centroid and 1 % brightness noise): lightcap's matching
// (pair hypotheses with seed voting, lazy greedy by support) and the whole EstimateLights, against the exhaustive
// baseline in the same binary: every ray pair that nearly meets is verified in all probes (O(R³) in the rays),
// greedy by support. docs/performance.md, docs/lights.md.
//
// Counters: blobs, lights found, lamps (truth, seen by ≥ 2 probes), wrong (lights whose blobs are not all of one
// lamp), pair_tests.
#include <benchmark/benchmark.h>

#include <map>
#include <set>

#include "host/lights/blob_matching.h"
#include "host/lights/light_estimator.h"
#include "host/lights/synthetic_lights.h"

namespace lightcap::lights {
namespace {

// The scene of `lamps` × `probes`: the probes' area grows with the count (≈ 0.4 m² per probe, as in the large
// scenario: 200 probes over 10 m × 8 m).
const SyntheticLightScene& Scene(int lamps, int probes) {
  static std::map<std::pair<int, int>, SyntheticLightScene> cache;
  auto it = cache.find({lamps, probes});
  if (it != cache.end()) return it->second;
  SyntheticSceneOptions o;
  o.num_lamps = lamps;
  o.num_probes = probes;
  const double half_x = 0.5 * std::sqrt(0.4 * probes * 1.25), half_y = half_x / 1.25;
  o.area_min_m = {-half_x, -half_y};
  o.area_max_m = {half_x, half_y};
  return cache.emplace(std::make_pair(lamps, probes), MakeSyntheticLightScene(o)).first->second;
}

void Report(benchmark::State& state, const SyntheticLightScene& s, const std::vector<std::vector<int>>& lights,
            const std::vector<BlobRay>& rays, long long pair_tests) {
  std::map<int, int> seen;
  for (const auto& v : s.blob_lamp)
    for (int j : v) ++seen[j];
  int lamps = 0;
  for (const auto& [j, n] : seen) lamps += n >= 2 ? 1 : 0;
  int wrong = 0;
  for (const std::vector<int>& l : lights) {
    std::set<int> ids;
    for (int r : l) ids.insert(s.blob_lamp[rays[r].probe_index][rays[r].blob_index]);
    wrong += ids.size() == 1 ? 0 : 1;
  }
  state.counters["blobs"] = static_cast<double>(rays.size());
  state.counters["lights"] = static_cast<double>(lights.size());
  state.counters["lamps"] = lamps;
  state.counters["wrong"] = wrong;
  state.counters["pair_tests"] = static_cast<double>(pair_tests);
}

void RunMatching(benchmark::State& state, bool exhaustive) {
  const SyntheticLightScene& s = Scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<BlobRay> rays = BuildRays(s.camera, s.views, s.blobs, 0.1);
  MatchingOptions o;
  o.exhaustive = exhaustive;
  Matching m;
  for (auto _ : state) {
    m = MatchBlobs(rays, s.views, o);
    benchmark::DoNotOptimize(m.lights.data());
  }
  Report(state, s, m.lights, rays, m.stats.pair_tests);
}

void BM_LightcapMatching(benchmark::State& state) { RunMatching(state, false); }
void BM_ExhaustiveMatchingBaseline(benchmark::State& state) { RunMatching(state, true); }

void BM_LightcapEstimateLights(benchmark::State& state) {
  const SyntheticLightScene& s = Scene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  LightEstimates e;
  for (auto _ : state) {
    e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
    benchmark::DoNotOptimize(e.lights.data());
  }
  state.counters["lights"] = static_cast<double>(e.lights.size());
  state.counters["not_ok"] = e.NumNotOk();
  state.counters["blobs"] = e.num_blobs;
}

BENCHMARK(BM_LightcapMatching)
    ->Args({4, 30})
    ->Args({16, 60})
    ->Args({16, 120})
    ->Args({50, 200})
    ->Unit(benchmark::kMillisecond);
// The baseline grows as R³: 50 × 200 (5000 blobs) would take hours, so it stops at 16 × 120.
BENCHMARK(BM_ExhaustiveMatchingBaseline)->Args({4, 30})->Args({16, 60})->Args({16, 120})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LightcapEstimateLights)
    ->Args({4, 30})
    ->Args({16, 60})
    ->Args({16, 120})
    ->Args({50, 200})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lightcap::lights
