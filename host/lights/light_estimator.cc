// Light estimation of a session: rays → matching → triangulation → direction and fall-off → photometric scale.
#include "host/lights/light_estimator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "common/base/error.h"
#include "host/solve/glog_quiet.h"

namespace lightcap::lights {
namespace {

std::string LightId(std::size_t i) {
  const std::string n = std::to_string(i);
  return "L" + std::string(n.size() < 2 ? 2 - n.size() : 0, '0') + n;
}

void ApplyPhotometric(const EstimateOptions& options, LightEstimates* e) {
  if (!options.photometric) return;
  const PhotometricReading& r = *options.photometric;
  const LightEstimate* ref = nullptr;
  if (r.light_id.empty()) {
    if (e->lights.size() != 1)
      throw InputError("--lux: name the light measured (E@D:LIGHT): the session has " +
                       std::to_string(e->lights.size()) + " lights");
    ref = &e->lights[0];
  } else {
    for (const LightEstimate& l : e->lights)
      if (l.id == r.light_id) ref = &l;
    if (ref == nullptr) throw InputError("--lux: no light '" + r.light_id + "' was found");
  }
  if (!ref->falloff.has_estimate || !(ref->falloff.k2 > 0))
    throw InputError("--lux: light " + ref->id + " has no fall-off estimate (" +
                     (ref->problems.empty() ? std::string("k2 <= 0") : ref->problems.front()) + ")");
  PhotometricScale s;
  s.reading = r;
  s.light_id = ref->id;
  // Inverse square law on the axis: I = E·d² candela.
  s.candela_per_unit = r.illuminance_lux * r.distance_m * r.distance_m / ref->falloff.k2;
  const double ref_rel = std::sqrt(std::max(0.0, ref->falloff.k_covariance(1, 1))) / ref->falloff.k2;
  for (LightEstimate& l : e->lights) {
    if (!l.falloff.has_estimate) continue;
    l.intensity_cd = s.candela_per_unit * l.falloff.k2;
    const double own_rel = std::sqrt(std::max(0.0, l.falloff.k_covariance(1, 1))) / std::abs(l.falloff.k2);
    // The reference itself is E·d² (the meter's own error is not known here); the others carry both k2 σs.
    l.intensity_sigma_cd =
        l.id == ref->id ? 0.0 : std::abs(*l.intensity_cd) * std::sqrt(own_rel * own_rel + ref_rel * ref_rel);
  }
  e->photometric = s;
}

}  // namespace

bool EstimateOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& what) {
    if (why) *why = what;
    return false;
  };
  if (!(centroid_sigma_px > 0) || !std::isfinite(centroid_sigma_px)) return fail("centroid sigma must be > 0 px");
  if (!(brightness_sigma_rel > 0) || !std::isfinite(brightness_sigma_rel)) return fail("brightness sigma must be > 0");
  if (!(gate_sigma > 0) || !std::isfinite(gate_sigma)) return fail("gate must be > 0 sigma");
  if (!(first_pass_angle_deg >= 0) || !(first_pass_angle_deg <= 10))
    return fail("the matching's first-pass angle must be in [0, 10] deg");
  if (photometric && (!(photometric->illuminance_lux > 0) || !(photometric->distance_m > 0) ||
                      !std::isfinite(photometric->illuminance_lux) || !std::isfinite(photometric->distance_m)))
    return fail("the lux reading needs E > 0 lux and D > 0 m");
  return true;
}

int LightEstimates::NumNotOk() const {
  int n = 0;
  for (const LightEstimate& l : lights) n += l.status == FalloffStatus::kOk ? 0 : 1;
  return n;
}

namespace {

Matching MatchRays(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views,
                   const EstimateOptions& options) {
  MatchingOptions mopt;
  mopt.triangulation.gate_sigma = options.gate_sigma;
  mopt.triangulation.min_triangulation_angle_deg = options.min_triangulation_angle_deg;
  mopt.exhaustive = options.exhaustive_matching;
  mopt.first_pass_angle_deg = options.first_pass_angle_deg;
  return MatchBlobs(rays, views, mopt);
}

TriangulationOptions LightTriangulationOptions(const EstimateOptions& options, double systematic_sigma_rad) {
  TriangulationOptions topt;
  topt.gate_sigma = options.gate_sigma;
  topt.min_triangulation_angle_deg = options.min_triangulation_angle_deg;
  topt.systematic_sigma_rad = systematic_sigma_rad;
  return topt;
}

std::string SystematicWarning(double sigma_rad) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "the rays miss their lights by more than their sigma explains (a systematic %.3f deg per ray, "
                "matched with it): a systematic pose error such as T_rig_cam or a moved camera; positions are "
                "biased beyond their sigma",
                sigma_rad * 180.0 / std::numbers::pi);
  return buf;
}

// The lights of a matching: triangulation, fall-off, the checks, ids in position order, single-probe blobs.
// `common`: with a refined rig offset, the views are rig-only (rig_offset.h) and every light's covariance takes the
// offset's common share (CommonOffsetCovariance) before its fall-off fit.
void FitLights(const std::vector<BlobRay>& rays, const std::vector<ProbeView>& views, const Matching& matching,
               double alpha, const EstimateOptions& options, const RigViews* common, LightEstimates* out) {
  LightEstimates& e = *out;
  e.matching = matching.stats;
  e.first_pass_angle_deg = options.first_pass_angle_deg;
  e.systematic_sigma_rad = matching.systematic_sigma_rad;
  if (matching.systematic_sigma_rad > 0) e.warnings.push_back(SystematicWarning(matching.systematic_sigma_rad));
  const TriangulationOptions topt = LightTriangulationOptions(options, matching.systematic_sigma_rad);
  FalloffOptions fopt;
  fopt.brightness_sigma_rel = options.brightness_sigma_rel;
  fopt.min_samples = options.min_falloff_samples;
  fopt.min_spread_deg = options.min_spread_deg;
  std::vector<char> assigned(rays.size(), 0);
  for (const std::vector<int>& members : matching.lights) {
    LightEstimate l;
    l.triangulation = TriangulateLight(rays, views, members, topt);
    l.num_gate_admitted = static_cast<int>(members.size());
    if (!l.triangulation.ok) continue;  // MatchBlobs keeps triangulable lights only; a failure here frees its rays
    if (common != nullptr)
      l.triangulation.covariance += CommonOffsetCovariance(rays, *common, l.triangulation.rays,
                                                           l.triangulation.position_m, common->prior.covariance);
    for (int r : l.triangulation.rays) assigned[r] = 1;
    std::vector<FalloffSample> samples;
    for (int r : l.triangulation.rays) {
      FalloffSample s;
      s.probe_position_m = rays[r].origin;
      s.theta_rad = rays[r].theta_rad;
      s.brightness_sum = rays[r].brightness_sum;
      s.saturated = rays[r].saturated;
      samples.push_back(s);
    }
    l.falloff = FitFalloff(l.triangulation.position_m, l.triangulation.covariance, samples, alpha, fopt);
    l.status = l.falloff.status;
    l.problems = l.falloff.problems;
    const double ray_limit = Chi2Upper(std::max(1, l.triangulation.dof), fopt.chi2_z);
    if (l.triangulation.dof > 0 && l.triangulation.chi2 > ray_limit) {
      if (l.status == FalloffStatus::kOk) l.status = FalloffStatus::kOutsideModel;
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "position: chi2 %.1f for %d degrees of freedom (limit %.1f): rays do not meet at one point "
                    "within their sigma",
                    l.triangulation.chi2, l.triangulation.dof, ray_limit);
      l.problems.push_back(buf);
    }
    for (std::size_t k = 0; k < l.triangulation.rays.size(); ++k) {
      const BlobRay& ray = rays[l.triangulation.rays[k]];
      LightObservation o;
      o.probe_index = ray.probe_index;
      o.blob_index = ray.blob_index;
      o.theta_rad = ray.theta_rad;
      if (l.falloff.has_estimate) o.phi_rad = l.falloff.phi_rad[k];
      o.distance_m = (ray.origin - l.triangulation.position_m).norm();
      o.intensity = l.falloff.intensity[k];
      o.saturated = ray.saturated;
      l.observations.push_back(o);
    }
    e.lights.push_back(std::move(l));
  }
  std::sort(e.lights.begin(), e.lights.end(), [](const LightEstimate& a, const LightEstimate& b) {
    const Eigen::Vector3d& p = a.triangulation.position_m;
    const Eigen::Vector3d& q = b.triangulation.position_m;
    return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
  });
  for (std::size_t i = 0; i < e.lights.size(); ++i) {
    e.lights[i].id = LightId(i);
    if (e.lights[i].status != FalloffStatus::kOk)
      e.warnings.push_back("light " + e.lights[i].id + " is " + FalloffStatusName(e.lights[i].status) + ": " +
                           (e.lights[i].problems.empty() ? std::string("?") : e.lights[i].problems.front()));
  }
  for (std::size_t r = 0; r < rays.size(); ++r) {
    if (assigned[r]) {
      ++e.num_matched_blobs;
      continue;
    }
    SingleProbeLight s;
    s.probe_index = rays[r].probe_index;
    s.blob_index = rays[r].blob_index;
    s.centroid_px = rays[r].centroid_px;
    s.origin_m = rays[r].origin;
    s.direction = rays[r].direction;
    s.brightness_sum = rays[r].brightness_sum;
    s.saturated = rays[r].saturated;
    e.single_probe_lights.push_back(s);
  }
  if (!e.single_probe_lights.empty())
    e.warnings.push_back(std::to_string(e.single_probe_lights.size()) +
                         " blobs match no light seen by another probe (single-probe lights, not triangulated)");
}

std::string RefinedNote(const RigOffsetResult& r) {
  const double rot_deg = r.increment.head<3>().norm() * 180.0 / std::numbers::pi;
  const double rot_sigma = std::sqrt(r.covariance.topLeftCorner<3, 3>().trace()) * 180.0 / std::numbers::pi;
  const double t_sigma = std::sqrt(r.covariance.bottomRightCorner<3, 3>().trace()) * 1e3;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "T_rig_cam refined from %d lights (%d rays): moved %.3f deg and %.2f mm from the prior; sigma "
                "%.4f deg, %.3f mm (observability %.3g)",
                r.num_lights, r.num_rays, rot_deg, r.increment.tail<3>().norm() * 1e3, rot_sigma, t_sigma,
                r.min_singular_value);
  return buf;
}

// The rig offset from the first matching's lights (rig_offset.h). When refined: *views become the rig-only poses
// at the refined T_rig_cam, *rays are rebuilt from them, *refined holds them split with the posterior as the prior
// (for each light's common share of the offset's covariance), and *matching is re-done when it needed a systematic
// floor (else its ray sets are kept: the ray indices are the same).
RigOffsetResult RefineRig(const EstimateOptions& options, std::vector<ProbeView>* views, std::vector<BlobRay>* rays,
                          Matching* matching, RigViews* refined) {
  const RigViews rv = SplitRigViews(*views, *options.rig_prior);
  const std::vector<BlobRay> rig_rays = RaysWithViews(*rays, rv.rig_only);
  // The matching's lights are the rays their triangulation used (MatchBlobs keeps t.rays).
  const RigOffsetResult r = RefineRigOffset(rig_rays, rv, matching->lights, options.rig_offset);
  if (!r.refined) return r;
  *views = ComposeViews(rv, r.T_rig_cam, Matrix6d::Zero());
  *refined = SplitRigViews(*views, RigOffsetPrior{r.T_rig_cam, r.covariance, Matrix6d::Zero(), "refined"});
  *rays = RaysWithViews(*rays, *views);
  if (matching->systematic_sigma_rad > 0) {
    *matching = MatchRays(*rays, *views, options);
  }
  return r;
}

}  // namespace

LightEstimates EstimateLights(const CameraIntrinsics& probe_camera, const std::vector<ProbeView>& views_in,
                              const session::ProbeBlobs& blobs, std::optional<double> radiometric_alpha,
                              const EstimateOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw InputError("estimate options: " + why);
  const solve::GlogQuiet quiet;
  LightEstimates e;
  e.radiometric_alpha = radiometric_alpha;
  if (!radiometric_alpha)
    e.warnings.push_back("radiometric_alpha is not measured: run lightcap radiometric; using alpha = 0");
  const double alpha = radiometric_alpha.value_or(0.0);
  int without_pose = 0;
  std::vector<ProbeView> views = views_in;
  std::vector<BlobRay> rays = BuildRays(probe_camera, views, blobs, options.centroid_sigma_px, &without_pose);
  if (without_pose > 0)
    e.warnings.push_back(std::to_string(without_pose) + " probes with blobs have no pose and take no part");
  e.num_probes = static_cast<int>(views.size());
  e.num_blobs = static_cast<int>(rays.size());
  Matching matching = MatchRays(rays, views, options);
  RigViews refined;
  if (options.rig_prior) {
    e.prior_systematic_sigma_rad = matching.systematic_sigma_rad;
    e.rig_offset = RefineRig(options, &views, &rays, &matching, &refined);
    e.warnings.push_back(e.rig_offset->refined ? RefinedNote(*e.rig_offset) : e.rig_offset->reason);
  }
  FitLights(rays, views, matching, alpha, options, e.rig_offset && e.rig_offset->refined ? &refined : nullptr, &e);
  ApplyPhotometric(options, &e);
  return e;
}

}  // namespace lightcap::lights
