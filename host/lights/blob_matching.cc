// Matching of blobs across probes to lights: pair hypotheses, seed voting, lazy greedy by support, re-assignment.
#include "host/lights/blob_matching.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <tuple>

#include "host/lights/falloff_fit.h"

namespace lightcap::lights {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

struct Context {
  const std::vector<BlobRay>& rays;
  const std::vector<ProbeView>& views;
  const MatchingOptions& options;
  // The gate of the current pass: the options' triangulation with its systematic floor s (probe_rays.h).
  TriangulationOptions topt;
  std::vector<std::vector<int>> rays_of_view;
  std::vector<char> taken;
  double min_sin2 = 0.0;
  MatchingStats stats;
  std::vector<int> stamp;  // per view, for counting distinct views
  int stamp_id = 0;
};

// The midpoint of the closest approach of rays a and b when they meet at ≥ the minimum angle, in front of both
// (≥ min_distance) and within the gate bound of both.
bool PairPoint(Context& c, const BlobRay& a, const BlobRay& b, Eigen::Vector3d* x) {
  ++c.stats.pair_tests;
  const double cos_ab = a.direction.dot(b.direction);
  const double sin2 = 1.0 - cos_ab * cos_ab;
  if (sin2 < c.min_sin2) return false;
  const Eigen::Vector3d w = a.origin - b.origin;
  const double dw_a = a.direction.dot(w), dw_b = b.direction.dot(w);
  const double s = (cos_ab * dw_b - dw_a) / sin2;  // along a
  const double t = (dw_b - cos_ab * dw_a) / sin2;  // along b
  if (s < c.options.triangulation.min_distance_m || t < c.options.triangulation.min_distance_m) return false;
  *x = 0.5 * (a.origin + s * a.direction + b.origin + t * b.direction);
  const double k = c.topt.gate_sigma, floor = c.topt.systematic_sigma_rad;
  return WithinGateBound(a, *x, k, floor) && WithinGateBound(b, *x, k, floor);
}

struct Hypothesis {
  int support = 0;  // distinct views whose ray passes the point
  double cost = 0;  // Σ (‖r‖/bound)² over them: ties go to the tighter point
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
};

// Every ray's partners: the rays of other views it nearly meets, with the meeting point and sin² of the angle.
// Computed once for all pairs (each pair once); re-scoring a seed later only filters out the taken rays.
struct Partner {
  int ray;
  float sin2;
  Eigen::Vector3d x;
};

std::vector<std::vector<Partner>> AllPartners(Context& c) {
  std::vector<std::vector<Partner>> partners(c.rays.size());
  for (std::size_t a = 0; a < c.rays.size(); ++a) {
    const BlobRay& ra = c.rays[a];
    for (std::size_t b = a + 1; b < c.rays.size(); ++b) {
      const BlobRay& rb = c.rays[b];
      if (ra.view == rb.view) continue;
      Eigen::Vector3d x;
      if (!PairPoint(c, ra, rb, &x)) continue;
      const float sin2 = static_cast<float>(ra.direction.cross(rb.direction).squaredNorm());
      partners[a].push_back({static_cast<int>(b), sin2, x});
      partners[b].push_back({static_cast<int>(a), sin2, x});
    }
  }
  for (auto& p : partners) {
    c.stats.hypotheses += static_cast<long long>(p.size());
    // Widest angle first: the best-conditioned points are the candidates (ScoreSeed).
    std::sort(p.begin(), p.end(), [](const Partner& u, const Partner& v) { return u.sin2 > v.sin2; });
  }
  return partners;
}

// The seed's best hypothesis among its free partners: of the kCandidates partner points at the widest angles (the
// best-conditioned depths along the seed), the one that most free partner rays pass through.
Hypothesis ScoreSeed(Context& c, int seed, const std::vector<Partner>& all) {
  constexpr int kCandidates = 12;
  const BlobRay& a = c.rays[seed];
  Hypothesis best;
  int tried = 0;
  for (const Partner& cand : all) {
    if (c.taken[cand.ray]) continue;
    if (++tried > kCandidates) break;
    ++c.stamp_id;
    c.stamp[a.view] = c.stamp_id;
    Hypothesis h;
    h.x = cand.x;
    h.support = 1;
    for (const Partner& k : all) {
      if (c.taken[k.ray]) continue;
      const BlobRay& r = c.rays[k.ray];
      if (c.stamp[r.view] == c.stamp_id) continue;
      Eigen::Vector2d res;
      if (!AngularResidual(r, cand.x, &res)) continue;
      const double bound = c.topt.gate_sigma * (r.sigma_fixed_rad + c.topt.systematic_sigma_rad +
                                                r.sigma_translation_m / (cand.x - r.origin).norm());
      const double q = res.squaredNorm() / (bound * bound);
      if (q > 1.0) continue;
      c.stamp[r.view] = c.stamp_id;
      ++h.support;
      h.cost += q;
    }
    if (h.support > best.support || (h.support == best.support && h.cost < best.cost)) best = h;
  }
  return best;
}

// Per view, the free ray nearest to x in whitened distance, if within the gate.
std::vector<int> Verify(Context& c, const Eigen::Vector3d& x) {
  ++c.stats.verifications;
  const double gate2 = c.topt.gate_sigma * c.topt.gate_sigma;
  std::vector<int> members;
  for (std::size_t v = 0; v < c.rays_of_view.size(); ++v) {
    int best = -1;
    double best_d2 = gate2;
    for (int t : c.rays_of_view[v]) {
      if (c.taken[t]) continue;
      const double d2 = WhitenedSquaredDistance(c.rays[t], c.views[v], x, c.topt.systematic_sigma_rad);
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = t;
      }
    }
    if (best >= 0) members.push_back(best);
  }
  return members;
}

// Verify → triangulate rounds from x; the members of the last round (may be fewer than min_probes).
std::vector<int> Consolidate(Context& c, Eigen::Vector3d x) {
  std::vector<int> members = Verify(c, x);
  for (int round = 1; round < c.options.verify_rounds; ++round) {
    Eigen::Vector3d next;
    if (members.size() < 2 || !LinearTriangulation(c.rays, members, &next)) break;
    std::vector<int> again = Verify(c, next);
    if (again == members) break;
    members = std::move(again);
  }
  return members;
}

void AcceptLight(Context& c, const std::vector<int>& members, std::vector<std::vector<int>>* lights) {
  for (int m : members) c.taken[m] = 1;
  lights->push_back(members);
}

void GreedyBySupport(Context& c, std::vector<std::vector<int>>* lights) {
  using Entry = std::tuple<int, double, int>;  // support, −cost, seed: the largest support first
  std::priority_queue<Entry> heap;
  const std::vector<std::vector<Partner>> partners = AllPartners(c);
  for (std::size_t s = 0; s < c.rays.size(); ++s) {
    const Hypothesis h = ScoreSeed(c, static_cast<int>(s), partners[s]);
    if (h.support >= c.options.min_probes) heap.emplace(h.support, -h.cost, static_cast<int>(s));
  }
  while (!heap.empty()) {
    const auto [support, neg_cost, seed] = heap.top();
    heap.pop();
    if (c.taken[seed]) continue;
    const Hypothesis h = ScoreSeed(c, seed, partners[seed]);
    if (h.support < c.options.min_probes) continue;
    if (h.support < support && !heap.empty() && h.support < std::get<0>(heap.top())) {
      heap.emplace(h.support, -h.cost, seed);  // lazy: supports only fall as rays are taken
      continue;
    }
    const std::vector<int> members = Consolidate(c, h.x);
    const bool has_seed = std::find(members.begin(), members.end(), seed) != members.end();
    if (static_cast<int>(members.size()) >= c.options.min_probes && has_seed) {
      AcceptLight(c, members, lights);
    }
  }
}

void Exhaustive(Context& c, std::vector<std::vector<int>>* lights) {
  struct Candidate {
    int support;
    Eigen::Vector3d x;
  };
  std::vector<Candidate> candidates;
  for (std::size_t a = 0; a < c.rays.size(); ++a)
    for (std::size_t b = a + 1; b < c.rays.size(); ++b) {
      if (c.rays[a].view == c.rays[b].view) continue;
      Eigen::Vector3d x;
      if (!PairPoint(c, c.rays[a], c.rays[b], &x)) continue;
      ++c.stats.hypotheses;
      candidates.push_back({static_cast<int>(Verify(c, x).size()), x});
    }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& p, const Candidate& q) { return p.support > q.support; });
  for (const Candidate& cand : candidates) {
    const std::vector<int> members = Consolidate(c, cand.x);
    if (static_cast<int>(members.size()) >= c.options.min_probes) AcceptLight(c, members, lights);
  }
}

// Every blob again, one-to-one per view against the triangulated lights; lights left with too few probes dissolve.
void Reassign(Context& c, std::vector<std::vector<int>>* lights) {
  const TriangulationOptions& topt = c.topt;
  const double gate2 = topt.gate_sigma * topt.gate_sigma;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int>> kept;
  for (const std::vector<int>& members : *lights) {
    const TriangulationResult t = TriangulateLight(c.rays, c.views, members, topt);
    if (!t.ok) continue;
    points.push_back(t.position_m);
    kept.emplace_back();
  }
  for (std::size_t v = 0; v < c.rays_of_view.size(); ++v) {
    std::vector<std::tuple<double, int, int>> pairs;  // d², ray, light
    for (int r : c.rays_of_view[v])
      for (std::size_t j = 0; j < points.size(); ++j) {
        const double d2 = WhitenedSquaredDistance(c.rays[r], c.views[v], points[j], topt.systematic_sigma_rad);
        if (d2 <= gate2) pairs.emplace_back(d2, r, static_cast<int>(j));
      }
    std::sort(pairs.begin(), pairs.end());
    std::vector<char> ray_used(c.rays.size(), 0);  // only this view's entries are touched
    std::vector<char> light_used(points.size(), 0);
    for (const auto& [d2, r, j] : pairs) {
      if (ray_used[r] || light_used[j]) continue;
      ray_used[r] = light_used[j] = 1;
      kept[j].push_back(r);
    }
  }
  lights->clear();
  std::fill(c.taken.begin(), c.taken.end(), 0);
  for (std::vector<int>& members : kept) {
    if (static_cast<int>(members.size()) < c.options.min_probes) continue;
    const TriangulationResult t = TriangulateLight(c.rays, c.views, members, topt);
    if (!t.ok || static_cast<int>(t.rays.size()) < c.options.min_probes) continue;
    std::vector<int> used = t.rays;
    std::sort(used.begin(), used.end());
    AcceptLight(c, used, lights);
  }
}

// Lights that are one source split in two (a first hypothesis took part of its rays): the union, one ray per view
// (the nearest to the union's point), triangulated; kept when it loses no more than 10 % of the rays to the gate
// and to view conflicts. Two distinct sources fail it: their rays conflict in every view that sees both, or miss
// the union's point.
void MergeSplitLights(Context& c, std::vector<std::vector<int>>* lights) {
  const TriangulationOptions& topt = c.topt;
  std::vector<Eigen::Vector3d> points(lights->size());
  std::vector<char> alive(lights->size(), 1);
  for (std::size_t j = 0; j < lights->size(); ++j)
    if (!LinearTriangulation(c.rays, (*lights)[j], &points[j])) alive[j] = 0;
  // Only lights this close are tried: a split source is within its gate (cm at the exact model); with a systematic
  // floor s the gate's angle k·√2·s (‖r‖ of a 2-axis floor) at the light's farthest probe is added.
  constexpr double kNearM = 0.25;
  std::vector<double> near(lights->size(), kNearM);
  const double floor_angle = topt.gate_sigma * std::sqrt(2.0) * topt.systematic_sigma_rad;
  for (std::size_t j = 0; j < lights->size() && floor_angle > 0; ++j)
    for (int r : (*lights)[j])
      near[j] = std::max(near[j], kNearM + std::tan(std::min(floor_angle, 0.5)) * (points[j] - c.rays[r].origin).norm());
  for (std::size_t a = 0; a < lights->size(); ++a) {
    for (std::size_t b = a + 1; b < lights->size() && alive[a]; ++b) {
      if (!alive[b] || (points[a] - points[b]).norm() > std::max(near[a], near[b])) continue;
      std::vector<int> all = (*lights)[a];
      all.insert(all.end(), (*lights)[b].begin(), (*lights)[b].end());
      Eigen::Vector3d x;
      if (!LinearTriangulation(c.rays, all, &x)) continue;
      std::vector<int> best_of_view(c.views.size(), -1);
      std::vector<double> best_d2(c.views.size(), 0.0);
      for (int r : all) {
        const int v = c.rays[r].view;
        const double d2 = WhitenedSquaredDistance(c.rays[r], c.views[v], x, topt.systematic_sigma_rad);
        if (best_of_view[v] < 0 || d2 < best_d2[v]) {
          best_of_view[v] = r;
          best_d2[v] = d2;
        }
      }
      std::vector<int> merged;
      for (int r : best_of_view)
        if (r >= 0) merged.push_back(r);
      const TriangulationResult t = TriangulateLight(c.rays, c.views, merged, topt);
      if (!t.ok || t.rays.size() < 0.9 * all.size()) continue;
      std::vector<int> used = t.rays;
      std::sort(used.begin(), used.end());
      (*lights)[a] = used;
      points[a] = t.position_m;
      alive[b] = 0;
      b = a;  // try every other light against the merged one again
    }
  }
  std::vector<std::vector<int>> kept;
  for (std::size_t j = 0; j < lights->size(); ++j)
    if (alive[j]) kept.push_back((*lights)[j]);
  *lights = std::move(kept);
}

// The systematic floor s the evidence asks for: over every light's rays at its triangulated point (exact-model
// weights, the gate of the current pass), the pooled whitened cost Σ rᵀ(Σ + s²·I)⁻¹r against its degrees of
// freedom D = Σ (2m − 3). 0 when the exact model passes (cost ≤ the χ²(D) quantile at z = 3.29, p ≈ 0.0005),
// else the s at which the cost equals D (bisection on log s; the cost falls monotonically in s).
double EstimateSystematicSigma(Context& c, const std::vector<std::vector<int>>& lights) {
  struct Miss {
    Eigen::Vector2d r;
    Eigen::Matrix2d cov;
  };
  std::vector<Miss> misses;
  double dof = 0;
  for (const std::vector<int>& members : lights) {
    const TriangulationResult t = TriangulateLight(c.rays, c.views, members, c.topt);
    if (!t.ok || t.dof <= 0) continue;
    dof += t.dof;
    for (int i : t.rays) {
      Miss m;
      if (!AngularResidual(c.rays[i], t.position_m, &m.r)) continue;
      m.cov = RayCovarianceAt(c.rays[i], c.views[c.rays[i].view], t.position_m);
      misses.push_back(m);
    }
  }
  if (dof <= 0) return 0.0;
  const auto cost = [&](double sigma) {
    double sum = 0;
    for (const Miss& m : misses) sum += m.r.dot((m.cov + sigma * sigma * Eigen::Matrix2d::Identity()).inverse() * m.r);
    return sum;
  };
  if (cost(0.0) <= Chi2Upper(dof, 3.29)) return 0.0;
  double lo = std::log(1e-7), hi = std::log(0.1);  // rad: far below any centroid σ; the linear domain's edge
  if (cost(std::exp(hi)) > dof) return std::exp(hi);
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cost(std::exp(mid)) > dof ? lo : hi) = mid;
  }
  return std::exp(hi);
}

// Re-gates the lights at the systematic floor the evidence gives, until it is stable (within 10 %, or 0 twice):
// re-assignment, merge, re-assignment from the lights' positions, never a new light (a lamp whose rays miss by a
// consistent rotation stays one light; rays beyond the new gate are freed).
void RegateByEvidence(Context& c, std::vector<std::vector<int>>* lights) {
  for (int round = 0; round < c.options.regate_rounds; ++round) {
    const double next = EstimateSystematicSigma(c, *lights);
    const double now = c.topt.systematic_sigma_rad;
    if (round > 0 && std::abs(next - now) <= 0.1 * now) break;
    c.topt.systematic_sigma_rad = next;
    Reassign(c, lights);
    MergeSplitLights(c, lights);
    Reassign(c, lights);
  }
}

}  // namespace

bool MatchingOptions::Check(std::string* why) const {
  if (!triangulation.Check(why)) return false;
  auto fail = [&](const char* what) {
    if (why) *why = what;
    return false;
  };
  if (min_probes < 2) return fail("min_probes must be >= 2");
  if (verify_rounds < 1) return fail("verify_rounds must be >= 1");
  if (!(first_pass_angle_deg >= 0) || !(first_pass_angle_deg <= 10))
    return fail("the first pass's angle must be in [0, 10] deg");
  if (regate_rounds < 1) return fail("regate_rounds must be >= 1");
  return true;
}

Matching MatchBlobs(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views,
                    const MatchingOptions& options) {
  Context c{rays, views, options, options.triangulation, {}, std::vector<char>(rays.size(), 0), 0.0, {}, {}, 0};
  c.rays_of_view.resize(views.size());
  c.stamp.assign(views.size(), 0);
  for (std::size_t i = 0; i < rays.size(); ++i) c.rays_of_view[rays[i].view].push_back(static_cast<int>(i));
  const double s = std::sin(options.triangulation.min_triangulation_angle_deg * kDegToRad);
  c.min_sin2 = s * s;
  Matching m;
  // The first pass: a gate with an angular floor (a ray within first_pass_angle_deg of a point always passes).
  c.topt.systematic_sigma_rad = options.first_pass_angle_deg * kDegToRad / options.triangulation.gate_sigma;
  if (options.exhaustive) {
    Exhaustive(c, &m.lights);
  } else {
    GreedyBySupport(c, &m.lights);
  }
  Reassign(c, &m.lights);
  MergeSplitLights(c, &m.lights);
  Reassign(c, &m.lights);
  m.first_pass_lights = static_cast<int>(m.lights.size());
  RegateByEvidence(c, &m.lights);
  m.systematic_sigma_rad = c.topt.systematic_sigma_rad;
  for (std::size_t i = 0; i < rays.size(); ++i)
    if (!c.taken[i]) m.unassigned.push_back(static_cast<int>(i));
  m.stats = c.stats;
  return m;
}

}  // namespace lightcap::lights
