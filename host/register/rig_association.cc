// Registration steps 1–4 (docs/registration.md "Method"): which witness observation is which rig marker. Usable
// detections, tracks per camera and colour, one world ray per track, candidate points where rays of one colour
// meet, and the assignment of candidates to markers by the rig's geometry (Kabsch); ghosts and unsteady tracks out.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "host/register/rig_geometry.h"
#include "host/register/rig_stages.h"

namespace lightcap::reg {
namespace {

// Two rays of one colour "meet" (are hypothesised to see the same marker) when they pass within this distance. It
// must cover the witnesses' calibration error at the rig's distance (a 0.05° pose error is 3.5 mm at 4 m, position
// σ ~1 mm) and the centroid noise (0.3 px ≈ 1 mm at 4 m), yet stay well below the 5-cm-plus spacing of the markers.
constexpr double kRayMeetTolerance_m = 0.02;
// The largest Kabsch residual of a marker for an assignment to count as the rig: the linear triangulations it is
// made from are good to a few mm (as above); a wrong identity is off by the marker spacing (≥ 0.1 m).
constexpr double kKabschTolerance_m = 0.01;
// Detections of one colour in consecutive frames of a camera belong to one track when they lie within
// max(kTrackLinkSigmas·σ, kTrackLinkMinPx): centroid noise is σ per axis, so 5σ links a still marker's detections
// with certainty while a marker moving faster than ~2 px per frame starts new tracks.
constexpr double kTrackLinkSigmas = 5.0;
constexpr double kTrackLinkMinPx = 2.0;
constexpr int kMaxCandidatesPerClass = 6;
constexpr int kMaxAssignments = 20000;

struct Candidate {
  int cls = -1;
  std::vector<int> tracks;  // sorted
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double spread = 0;  // RMS ray distance, m
};

std::string CameraList(const std::vector<WitnessCamera>& cams, const std::set<int>& ids) {
  std::string s;
  for (int c : ids) s += (s.empty() ? "" : ", ") + cams[c].id;
  return s;
}

// The colour classes of the rig: the class index of each name, and the markers of each class.
struct Classes {
  std::map<std::string, int> of;
  std::vector<std::vector<int>> markers;
};

Classes MarkerClasses(const Rig& rig) {
  Classes c;
  for (const RigMarker& m : rig.markers) {
    if (!c.of.count(m.color_class)) {
      c.of[m.color_class] = static_cast<int>(c.markers.size());
      c.markers.emplace_back();
    }
    c.markers[c.of[m.color_class]].push_back(static_cast<int>(&m - rig.markers.data()));
  }
  return c;
}

// 1. Usable detections; *frames_of_cam: the frames of each camera.
void UsableDetections(const Classes& classes, const std::vector<MarkerObservation>& obs, const std::vector<int>& subset,
                      Association* a, std::map<int, std::set<uint64_t>>* frames_of_cam) {
  for (int i : subset) {
    const MarkerObservation& o = obs[i];
    const auto cls = classes.of.find(o.color_class);
    if (cls == classes.of.end()) {
      a->rejected.push_back({i, "colour class '" + o.color_class + "' is not on the rig"});
      continue;
    }
    if (!o.uv_px.allFinite() || !(o.sigma_px > 0) || !std::isfinite(o.sigma_px)) {
      a->rejected.push_back({i, "not a finite centroid with σ > 0"});
      continue;
    }
    Prep p;
    p.obs = i;
    p.cam = o.camera;
    p.cls = cls->second;
    a->preps.push_back(p);
    (*frames_of_cam)[o.camera].insert(o.frame_index);
  }
}

// 2. Tracks per camera and class (preps are in time order: obs are sorted by time).
void LinkTracks(const std::vector<MarkerObservation>& obs, Association* a) {
  std::vector<Track>& tracks = a->tracks;
  std::map<std::pair<int, int>, std::vector<int>> tracks_of;  // (camera, class) → its tracks
  for (int pi = 0; pi < static_cast<int>(a->preps.size()); ++pi) {
    Prep& p = a->preps[pi];
    const MarkerObservation& o = obs[p.obs];
    const double link = std::max(kTrackLinkMinPx, kTrackLinkSigmas * o.sigma_px);
    int best = -1;
    double best_d = link;
    std::vector<int>& same = tracks_of[{p.cam, p.cls}];
    for (int t : same) {
      const Track& tr = tracks[t];
      if (tr.last_frame == o.frame_index) continue;
      const double d = (tr.last_uv - o.uv_px).norm();
      if (d <= best_d) {
        best_d = d;
        best = t;
      }
    }
    if (best < 0) {
      best = static_cast<int>(tracks.size());
      tracks.push_back(Track{p.cam, p.cls, {}, {}, 0, Eigen::Vector3d::UnitZ(), false, true});
      same.push_back(best);
    }
    Track& tr = tracks[best];
    tr.preps.push_back(pi);
    tr.last_uv = o.uv_px;
    tr.last_frame = o.frame_index;
    p.track = best;
  }
}

// The world ray of a track through its mean centroid; false when it is outside the camera model's domain.
bool TrackRay(const std::vector<WitnessCamera>& cams, const std::vector<MarkerObservation>& obs,
              const std::vector<Prep>& preps, const Track& tr, Eigen::Vector3d* dir) {
  std::vector<int> dets;
  for (int pi : tr.preps) dets.push_back(preps[pi].obs);
  const WitnessCamera& cam = cams[tr.cam];
  Eigen::Vector3d bearing;
  if (!Unproject(cam.intrinsics, MeanObservation(obs, dets).uv_px, &bearing).ok() || !bearing.allFinite()) {
    return false;
  }
  *dir = (cam.T_world_cam.rotation * bearing).normalized();
  return true;
}

// 3. Rays: one per track, through its mean centroid (the detections of a still marker agree to their noise, so
// one unprojection serves them all). Returns the cameras that see a valid track.
std::set<int> TrackRays(const std::vector<WitnessCamera>& cams, const std::vector<MarkerObservation>& obs,
                        const std::map<int, std::set<uint64_t>>& frames_of_cam, Association* a) {
  std::set<int> seeing;
  for (Track& tr : a->tracks) {
    if (!TrackRay(cams, obs, a->preps, tr, &tr.dir)) {
      tr.valid = false;
      for (int pi : tr.preps) {
        a->rejected.push_back({a->preps[pi].obs, "outside the camera model's domain"});
        a->preps[pi].rejected = true;
      }
      continue;
    }
    seeing.insert(tr.cam);
    // A still marker is in (nearly) every frame of its camera; a track in fewer than half is a moving marker or
    // a flickering blob.
    tr.steady = 2 * tr.preps.size() >= frames_of_cam.at(tr.cam).size();
    a->had_unsteady = a->had_unsteady || !tr.steady;
  }
  return seeing;
}

// The candidate grown from the point X where two rays meet: the closest track of every camera within the
// tolerance, twice (X re-intersected from them). Empty tracks when fewer than two remain.
Candidate GrowCandidate(const std::vector<Track>& tracks, const std::vector<int>& ts, const CameraBlocks& blocks,
                        int cls, Eigen::Vector3d X) {
  std::vector<int> members;
  for (int pass = 0; pass < 2; ++pass) {
    std::map<int, std::pair<double, int>> best_of_cam;
    for (int t : ts) {
      double depth;
      const double d = RayDistance(blocks.centre[tracks[t].cam], tracks[t].dir, X, &depth);
      if (depth <= 0 || d > kRayMeetTolerance_m) continue;
      auto it = best_of_cam.find(tracks[t].cam);
      if (it == best_of_cam.end() || d < it->second.first) best_of_cam[tracks[t].cam] = {d, t};
    }
    members.clear();
    for (const auto& [cam, dt] : best_of_cam) members.push_back(dt.second);
    if (members.size() < 2) break;
    std::vector<Eigen::Vector3d> os, ds;
    for (int t : members) {
      os.push_back(blocks.centre[tracks[t].cam]);
      ds.push_back(tracks[t].dir);
    }
    if (!IntersectRays(os, ds, &X)) {
      members.clear();
      break;
    }
  }
  Candidate c;
  if (members.size() < 2) return c;
  std::sort(members.begin(), members.end());
  c.cls = cls;
  c.tracks = members;
  c.point = X;
  double ss = 0, depth;
  for (int t : members) ss += std::pow(RayDistance(blocks.centre[tracks[t].cam], tracks[t].dir, X, &depth), 2);
  c.spread = std::sqrt(ss / members.size());
  return c;
}

// 4a. Candidates of one class: rays of steady tracks from different cameras that meet; those whose tracks are a
// subset of a bigger one's dropped, the best supported kept.
std::vector<Candidate> ClassCandidates(const std::vector<Track>& tracks, const CameraBlocks& blocks, int cls) {
  std::vector<int> ts;
  for (int t = 0; t < static_cast<int>(tracks.size()); ++t)
    if (tracks[t].cls == cls && tracks[t].steady) ts.push_back(t);
  std::vector<Candidate> found;
  for (std::size_t a = 0; a < ts.size(); ++a) {
    for (std::size_t b = a + 1; b < ts.size(); ++b) {
      const Track &ta = tracks[ts[a]], &tb = tracks[ts[b]];
      if (ta.cam == tb.cam) continue;
      // A pair already inside a candidate grows into that candidate again (the growth takes the closest track
      // of every camera around the same point): skip it.
      bool known = false;
      for (const Candidate& c : found)
        known = known || (std::binary_search(c.tracks.begin(), c.tracks.end(), ts[a]) &&
                          std::binary_search(c.tracks.begin(), c.tracks.end(), ts[b]));
      if (known) continue;
      Eigen::Vector3d X;
      if (!IntersectRays({blocks.centre[ta.cam], blocks.centre[tb.cam]}, {ta.dir, tb.dir}, &X)) continue;
      double da, db;
      if (RayDistance(blocks.centre[ta.cam], ta.dir, X, &da) > 0.5 * kRayMeetTolerance_m || da <= 0) continue;
      if (RayDistance(blocks.centre[tb.cam], tb.dir, X, &db) > 0.5 * kRayMeetTolerance_m || db <= 0) continue;
      Candidate c = GrowCandidate(tracks, ts, blocks, cls, X);
      if (c.tracks.empty()) continue;
      bool duplicate = false;
      for (const Candidate& k : found) duplicate = duplicate || k.tracks == c.tracks;
      if (!duplicate) found.push_back(std::move(c));
    }
  }
  std::vector<Candidate> kept;
  std::sort(found.begin(), found.end(), [](const Candidate& x, const Candidate& y) {
    return x.tracks.size() != y.tracks.size() ? x.tracks.size() > y.tracks.size() : x.spread < y.spread;
  });
  for (const Candidate& c : found) {
    bool subset_of = false;
    for (const Candidate& k : kept)
      subset_of = subset_of || std::includes(k.tracks.begin(), k.tracks.end(), c.tracks.begin(), c.tracks.end());
    if (!subset_of && static_cast<int>(kept.size()) < kMaxCandidatesPerClass) kept.push_back(c);
  }
  return kept;
}

// 4b. The search over assignments of candidates to markers (depth first, one marker per level, each marker
// assigned a candidate of its class or none): the one with the most markers, then the smallest Kabsch residual.
struct AssignmentSearch {
  const Rig& rig;
  const Classes& classes;
  const std::vector<std::vector<Candidate>>& candidates;
  int num_markers;
  std::vector<int> choice, best_choice, best_bad_choice;
  int best_count = 0, evaluated = 0;
  double best_residual = 0, best_bad_residual = std::numeric_limits<double>::infinity();
  bool collinear_only = false;
  std::vector<double> best_bad_residuals;
  std::set<int> used_tracks;

  AssignmentSearch(const Rig& r, const Classes& c, const std::vector<std::vector<Candidate>>& cands)
      : rig(r), classes(c), candidates(cands), num_markers(static_cast<int>(r.markers.size())) {
    choice.assign(num_markers, -1);
  }
  int ClassOf(int m) const { return classes.of.at(rig.markers[m].color_class); }

  // The assignment in `choice`, complete: is it the best so far?
  void Evaluate() {
    std::vector<Eigen::Vector3d> src, dst;
    std::vector<int> ids;
    for (int k = 0; k < num_markers; ++k) {
      if (choice[k] < 0) continue;
      src.push_back(rig.markers[k].position_rig_m);
      dst.push_back(candidates[ClassOf(k)][choice[k]].point);
      ids.push_back(k);
    }
    const int count = static_cast<int>(src.size());
    if (count < 3 || count < best_count) return;
    ++evaluated;
    if (LineDeviation(src) <= kCollinear_m) {
      if (best_count == 0) collinear_only = true;
      if (best_bad_choice.empty()) best_bad_choice = choice;
      return;
    }
    Rigid3d T;
    double max_r;
    std::vector<double> rs;
    if (!FitRigid(src, dst, &T, &max_r, &rs)) return;
    if (max_r > kKabschTolerance_m) {
      if (max_r < best_bad_residual) {
        best_bad_residual = max_r;
        best_bad_choice = choice;
        best_bad_residuals.assign(num_markers, 0.0);
        for (int k = 0; k < count; ++k) best_bad_residuals[ids[k]] = rs[k];
      }
      return;
    }
    if (count > best_count || max_r < best_residual) {
      best_count = count;
      best_residual = max_r;
      best_choice = choice;
      collinear_only = false;
    }
  }

  void Search(int m) {
    if (evaluated >= kMaxAssignments) return;
    if (m == num_markers) return Evaluate();
    const int cls = ClassOf(m);
    for (int c = 0; c < static_cast<int>(candidates[cls].size()); ++c) {
      const Candidate& cand = candidates[cls][c];
      bool clash = false;
      for (int t : cand.tracks) clash = clash || used_tracks.count(t);
      if (clash) continue;
      choice[m] = c;
      for (int t : cand.tracks) used_tracks.insert(t);
      Search(m + 1);
      for (int t : cand.tracks) used_tracks.erase(t);
      choice[m] = -1;
    }
    Search(m + 1);
  }

  // The problem when no assignment fits: too few markers, collinear ones, or the best residual.
  std::string Failure() const {
    std::vector<std::string> found_ids;
    for (int m = 0; m < num_markers; ++m)
      if (!candidates[ClassOf(m)].empty()) found_ids.push_back(rig.markers[m].id);
    std::string list;
    for (const std::string& id : found_ids) list += (list.empty() ? "" : ", ") + id;
    if (collinear_only || (!best_bad_choice.empty() && best_bad_residuals.empty())) {
      std::string line;
      for (int m = 0; m < num_markers; ++m)
        if (best_bad_choice[m] >= 0) line += (line.empty() ? "" : ", ") + rig.markers[m].id;
      return std::to_string(found_ids.size()) + " of " + std::to_string(num_markers) +
             " markers found, need 3 not collinear: " + line + " are on one line";
    }
    if (!best_bad_residuals.empty()) {
      std::string bad;
      for (int m = 0; m < num_markers; ++m)
        if (best_bad_residuals[m] > kKabschTolerance_m) bad += (bad.empty() ? "" : ", ") + rig.markers[m].id;
      return "inconsistent geometry: the best assignment leaves a " + Length(best_bad_residual, "cm") +
             " Kabsch residual (markers " + bad + ")";
    }
    return std::to_string(found_ids.size()) + " of " + std::to_string(num_markers) + " markers found" +
           (list.empty() ? "" : " (" + list + ")") + " in two or more cameras, need 3";
  }
};

// Ghosts, and the observations of every assigned marker.
void AssignObservations(const Rig& rig, const Classes& classes, const std::vector<std::vector<Candidate>>& candidates,
                        const std::vector<int>& best_choice, Association* a) {
  const int num_markers = static_cast<int>(rig.markers.size());
  std::vector<int> marker_of_track(a->tracks.size(), -1);
  for (int m = 0; m < num_markers; ++m) {
    if (best_choice[m] < 0) continue;
    for (int t : candidates[classes.of.at(rig.markers[m].color_class)][best_choice[m]].tracks) marker_of_track[t] = m;
  }
  a->preps_of_marker.assign(num_markers, {});
  for (int pi = 0; pi < static_cast<int>(a->preps.size()); ++pi) {
    Prep& p = a->preps[pi];
    if (p.rejected) continue;
    const int m = marker_of_track[p.track];
    if (m >= 0) {
      a->preps_of_marker[m].push_back(pi);
    } else {
      a->rejected.push_back({p.obs, a->tracks[p.track].steady ? "ghost" : "not stationary"});
      p.rejected = true;
    }
  }
}

}  // namespace

std::string Length(double m, const char* unit) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f %s", unit[0] == 'c' ? m * 1e2 : m * 1e3, unit);
  return buf;
}

Association Associate(const Rig& rig, const std::vector<WitnessCamera>& cams, const CameraBlocks& blocks,
                      const std::vector<MarkerObservation>& obs, const std::vector<int>& subset) {
  Association a;
  const Classes classes = MarkerClasses(rig);
  std::map<int, std::set<uint64_t>> frames_of_cam;
  UsableDetections(classes, obs, subset, &a, &frames_of_cam);
  LinkTracks(obs, &a);
  const std::set<int> seeing = TrackRays(cams, obs, frames_of_cam, &a);
  if (seeing.size() < 2) {
    a.camera_problem = true;
    a.problem = seeing.empty() ? "rig seen by no witness camera"
                               : "rig seen by fewer than two cameras (" + CameraList(cams, seeing) + ")";
    return a;
  }
  std::vector<std::vector<Candidate>> candidates(classes.markers.size());
  for (int cls = 0; cls < static_cast<int>(classes.markers.size()); ++cls)
    candidates[cls] = ClassCandidates(a.tracks, blocks, cls);
  AssignmentSearch search(rig, classes, candidates);
  search.Search(0);
  if (search.best_choice.empty()) {
    a.problem = search.Failure();
    return a;
  }
  AssignObservations(rig, classes, candidates, search.best_choice, &a);
  return a;
}

void RefreshTrackRays(const std::vector<WitnessCamera>& cams, const std::vector<MarkerObservation>& obs,
                      Association* a) {
  for (Track& tr : a->tracks) {
    Eigen::Vector3d dir;
    if (tr.valid && TrackRay(cams, obs, a->preps, tr, &dir)) tr.dir = dir;
  }
}

}  // namespace lightcap::reg
