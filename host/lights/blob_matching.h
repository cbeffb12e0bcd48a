// Matching of blobs across probes to light sources, no user input, unknown number of lights (DESIGN §2.3,
// docs/lights.md "Matching").
//
// First pass, every gate with an angular floor (first_pass_angle_deg; docs/lights.md "Matching"): hypotheses from
// ray pairs that nearly meet (every pair tested once; each seed ray's widest-angle partner points are scored by how
// many of its partners pass through them), greedy by support with lazy re-scoring, verification in every probe (at
// most one blob per probe per light), then a one-to-one re-assignment of every blob to the triangulated lights, a
// merge of lights that are one source split in two, and a second re-assignment. Then the systematic floor the
// lights' misses give (0 when the exact model explains them) and the lights re-gated at k σ with it: re-assignment,
// merge, re-assignment, never a new light (a lamp is not split by a consistent rotation of its rays). Blobs no
// light takes are single-probe lights.
//
//   const std::vector<BlobRay> rays = BuildRays(camera, views, blobs, 0.1);
//   const Matching m = MatchBlobs(rays, views, {});
//   for (const std::vector<int>& light : m.lights) ...   // ray indices, one per probe view
#pragma once

#include <string>
#include <vector>

#include "host/lights/light_triangulation.h"
#include "host/lights/probe_rays.h"

namespace lightcap::lights {

struct MatchingOptions {
  // The gate of every ray–point test, the smallest angle a ray pair must meet at to make a hypothesis, and the
  // distance a hypothesis must keep from every probe: matching applies the triangulation's own rules, and
  // triangulates its lights with them.
  TriangulationOptions triangulation;
  int min_probes = 2;                        // probes a light needs to be kept
  int verify_rounds = 8;                     // verify → triangulate rounds per accepted hypothesis (until stable)
  // The first pass's angular floor: a ray within this angle of a light's point always passes its gate (a
  // systematic pose error — a rig offset, a moved camera — makes rays miss by far more than their σ).
  double first_pass_angle_deg = 1.0;
  int regate_rounds = 4;  // estimate the systematic floor → re-gate rounds after the first pass (until stable)
  // Exhaustive baseline (for the bench): every ray pair's point is verified in all probes (O(R³)); off = the
  // seed voting of the header comment.
  bool exhaustive = false;
  bool Check(std::string* why) const;
};

struct MatchingStats {
  long long pair_tests = 0;     // ray pairs tested for a near-intersection
  long long hypotheses = 0;     // pairs that passed
  long long verifications = 0;  // point verifications in all probes
};

struct Matching {
  std::vector<std::vector<int>> lights;  // per light, ray indices (distinct views), sorted
  std::vector<int> unassigned;           // rays no light takes
  MatchingStats stats;
  int first_pass_lights = 0;  // lights after the first pass
  // The systematic floor of the final gate (rad; 0 when the exact model explains the misses): the gate is
  // triangulation.gate_sigma σ with σ² = the ray's covariance + s²·I. Triangulate the lights with it.
  double systematic_sigma_rad = 0.0;
};

Matching MatchBlobs(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views,
                    const MatchingOptions& options);

}  // namespace lightcap::lights
