// Estimated lights against the truth: nearest-position assignment and the paper's table.
#include "host/lights/light_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <tuple>

namespace lightcap::lights {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string VecText(const Eigen::Vector3d& v, int digits) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.*f, %.*f, %.*f]", digits, v.x(), digits, v.y(), digits, v.z());
  return buf;
}

std::string Row(const std::string& name, const std::string& est, const std::string& truth, const std::string& err) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-16s %-28s %-28s %s\n", name.c_str(), est.c_str(), truth.c_str(), err.c_str());
  return buf;
}

std::string Fmt(const char* fmt, double a, double b = 0) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

}  // namespace

LightComparison CompareLights(const std::vector<LightRecord>& lights, const session::Truth& truth,
                              double max_distance_m) {
  LightComparison c;
  for (const session::TruthLamp& lamp : truth.lamps) {
    LampComparison lc;
    lc.lamp = &lamp;
    for (const session::TruthProbe& p : truth.probes)
      lc.seen_by += std::count(p.lamps_seen.begin(), p.lamps_seen.end(), lamp.id) > 0 ? 1 : 0;
    c.lamps.push_back(lc);
  }
  std::vector<std::tuple<double, int, int>> pairs;
  for (std::size_t a = 0; a < c.lamps.size(); ++a)
    for (std::size_t b = 0; b < lights.size(); ++b) {
      if (!lights[b].position_m) continue;
      const double d = (*lights[b].position_m - c.lamps[a].lamp->position_m).norm();
      if (d <= max_distance_m) pairs.emplace_back(d, static_cast<int>(a), static_cast<int>(b));
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> light_used(lights.size(), 0);
  for (const auto& [d, a, b] : pairs) {
    LampComparison& lc = c.lamps[a];
    if (lc.light != nullptr || light_used[b]) continue;
    light_used[b] = 1;
    lc.light = &lights[b];
    lc.position_error_m = d;
    const session::TruthLamp& t = *lc.lamp;
    if (lc.light->direction)
      lc.direction_error_deg =
          std::atan2(lc.light->direction->cross(t.direction).norm(), lc.light->direction->dot(t.direction)) * kRadToDeg;
    if (lc.light->k2) lc.k2_relative_error = (*lc.light->k2 - t.k2) / t.k2;
    if (lc.light->beam_angle_deg) lc.beam_angle_error_deg = *lc.light->beam_angle_deg - t.BeamAngleRad() * kRadToDeg;
  }
  for (const LampComparison& lc : c.lamps) c.missed += lc.light == nullptr && lc.seen_by >= 2 ? 1 : 0;
  for (std::size_t b = 0; b < lights.size(); ++b)
    if (!light_used[b]) c.false_lights.push_back(&lights[b]);
  return c;
}

std::string LightComparison::ToText() const {
  std::string s;
  int found = 0, expected = 0;
  for (const LampComparison& lc : lamps) {
    const session::TruthLamp& t = *lc.lamp;
    expected += lc.seen_by >= 2 ? 1 : 0;
    if (lc.light == nullptr) {
      s += "lamp " + t.id + ": " +
           (lc.seen_by >= 2 ? "MISSED (seen by " + std::to_string(lc.seen_by) + " probes)\n"
                            : "not triangulable (seen by " + std::to_string(lc.seen_by) + " probe(s))\n");
      continue;
    }
    ++found;
    const LightRecord& l = *lc.light;
    s += "lamp " + t.id + " = light " + l.id + " (" + l.status + ", " + std::to_string(l.num_probes) + " probes)\n";
    s += Row("", "estimated", "truth", "error");
    std::string pos_err = Fmt("%.2f mm", lc.position_error_m * 1e3);
    if (l.position_sigma_m) pos_err += Fmt(" (sigma %.2f mm)", l.position_sigma_m->norm() * 1e3);
    s += Row("position (m)", VecText(*l.position_m, 4), VecText(t.position_m, 4), pos_err);
    s +=
        Row("direction", l.direction ? VecText(*l.direction, 4) : "-", VecText(t.direction, 4),
            lc.direction_error_deg ? Fmt("%.3f deg", *lc.direction_error_deg) +
                                         (l.direction_sigma_deg ? Fmt(" (sigma %.3f deg)", *l.direction_sigma_deg) : "")
                                   : "-");
    s += Row("k2 (peak)", l.k2 ? Fmt("%.2f", *l.k2) : "-", Fmt("%.2f", t.k2),
             lc.k2_relative_error ? Fmt("%+.3f %%", *lc.k2_relative_error * 100) +
                                        (l.k2_sigma ? Fmt(" (sigma %.3f %%)", *l.k2_sigma / t.k2 * 100) : "")
                                  : "-");
    s += Row("beam angle (deg)", l.beam_angle_deg ? Fmt("%.3f", *l.beam_angle_deg) : "-",
             Fmt("%.3f", t.BeamAngleRad() * kRadToDeg),
             lc.beam_angle_error_deg
                 ? Fmt("%+.3f deg", *lc.beam_angle_error_deg) +
                       (l.beam_angle_sigma_deg ? Fmt(" (sigma %.3f deg)", *l.beam_angle_sigma_deg) : "")
                 : "-");
  }
  for (const LightRecord* f : false_lights)
    s += "light " + f->id + ": FALSE (no lamp within reach" +
         (f->position_m ? " of " + VecText(*f->position_m, 3) : std::string()) + ")\n";
  s += "found " + std::to_string(found) + " of " + std::to_string(expected) + " lamps seen by >= 2 probes, " +
       std::to_string(missed) + " missed, " + std::to_string(false_lights.size()) + " false lights\n";
  return s;
}

}  // namespace lightcap::lights
