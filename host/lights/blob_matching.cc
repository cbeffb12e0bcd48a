// Matching of blobs across probes to lights: pair hypotheses, seed voting, lazy greedy by support, re-assignment.
#include "host/lights/blob_matching.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <tuple>

namespace lightcap::lights {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

struct Context {
  const std::vector<BlobRay>& rays;
  const std::vector<ProbeView>& views;
  const MatchingOptions& options;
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
  return WithinGateBound(a, *x, c.options.triangulation.gate_sigma) && WithinGateBound(b, *x, c.options.triangulation.gate_sigma);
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
      const double bound =
          c.options.triangulation.gate_sigma * (r.sigma_fixed_rad + r.sigma_translation_m / (cand.x - r.origin).norm());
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
  const double gate2 = c.options.triangulation.gate_sigma * c.options.triangulation.gate_sigma;
  std::vector<int> members;
  for (std::size_t v = 0; v < c.rays_of_view.size(); ++v) {
    int best = -1;
    double best_d2 = gate2;
    for (int t : c.rays_of_view[v]) {
      if (c.taken[t]) continue;
      const double d2 = WhitenedSquaredDistance(c.rays[t], c.views[v], x);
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
  const TriangulationOptions& topt = c.options.triangulation;
  const double gate2 = c.options.triangulation.gate_sigma * c.options.triangulation.gate_sigma;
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
        const double d2 = WhitenedSquaredDistance(c.rays[r], c.views[v], points[j]);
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
  const TriangulationOptions& topt = c.options.triangulation;
  std::vector<Eigen::Vector3d> points(lights->size());
  std::vector<char> alive(lights->size(), 1);
  for (std::size_t j = 0; j < lights->size(); ++j)
    if (!LinearTriangulation(c.rays, (*lights)[j], &points[j])) alive[j] = 0;
  constexpr double kNearM = 0.25;  // only lights this close are tried (a split source is within its gate, cm)
  for (std::size_t a = 0; a < lights->size(); ++a) {
    for (std::size_t b = a + 1; b < lights->size() && alive[a]; ++b) {
      if (!alive[b] || (points[a] - points[b]).norm() > kNearM) continue;
      std::vector<int> all = (*lights)[a];
      all.insert(all.end(), (*lights)[b].begin(), (*lights)[b].end());
      Eigen::Vector3d x;
      if (!LinearTriangulation(c.rays, all, &x)) continue;
      std::vector<int> best_of_view(c.views.size(), -1);
      std::vector<double> best_d2(c.views.size(), 0.0);
      for (int r : all) {
        const int v = c.rays[r].view;
        const double d2 = WhitenedSquaredDistance(c.rays[r], c.views[v], x);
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

}  // namespace

bool MatchingOptions::Check(std::string* why) const {
  if (!triangulation.Check(why)) return false;
  auto fail = [&](const char* what) {
    if (why) *why = what;
    return false;
  };
  if (min_probes < 2) return fail("min_probes must be >= 2");
  if (verify_rounds < 1) return fail("verify_rounds must be >= 1");
  return true;
}

Matching MatchBlobs(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views,
                    const MatchingOptions& options) {
  Context c{rays, views, options, {}, std::vector<char>(rays.size(), 0), 0.0, {}, {}, 0};
  c.rays_of_view.resize(views.size());
  c.stamp.assign(views.size(), 0);
  for (std::size_t i = 0; i < rays.size(); ++i) c.rays_of_view[rays[i].view].push_back(static_cast<int>(i));
  const double s = std::sin(options.triangulation.min_triangulation_angle_deg * kDegToRad);
  c.min_sin2 = s * s;
  Matching m;
  if (options.exhaustive) {
    Exhaustive(c, &m.lights);
  } else {
    GreedyBySupport(c, &m.lights);
  }
  Reassign(c, &m.lights);
  MergeSplitLights(c, &m.lights);
  Reassign(c, &m.lights);
  for (std::size_t i = 0; i < rays.size(); ++i)
    if (!c.taken[i]) m.unassigned.push_back(static_cast<int>(i));
  m.stats = c.stats;
  return m;
}

}  // namespace lightcap::lights
