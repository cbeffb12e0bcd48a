// The reader contract (tests/fuzz/reader_contract.h) for sim/'s scenario reader.
#include <cmath>

#include "sim/scenario.h"
#include "tests/fuzz/reader_contract.h"

namespace lightcap::fuzz {

// A scenario has no writer of its own: its numbers must be finite.
Verdict CheckScenario(std::string_view bytes) {
  return RunReader("scenario.yaml", [&] {
    const sim::Scenario s = sim::ParseScenario(std::string(bytes), "scenario.yaml");
    for (const Verdict& v : {Finite(s.fps, "fps"), Finite(s.heartbeat_interval_s, "heartbeat_interval_s"),
                             Finite(s.probe_max_field_angle_rad, "probe field angle")})
      if (!v.empty()) return v;
    for (const sim::ScenarioLamp& l : s.lamps) {
      if (!l.position_m.allFinite() || !l.direction.allFinite() || !std::isfinite(l.k1) || !std::isfinite(l.k2) ||
          !std::isfinite(l.radius_m))
        return "lamp " + l.id + ": a number that is not finite";
    }
    for (double t : s.probe_exposure.exposure_times_s)
      if (!std::isfinite(t)) return Verdict("an exposure time is not finite");
    return Verdict();
  });
}

}  // namespace lightcap::fuzz
