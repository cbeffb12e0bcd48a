// Estimated lights against a simulated session's truth, in the paper's table form (DESIGN §2.6): per lamp the
// estimated / true / error of position, direction, k2 and beam angle. Behind lightcap compare.
#pragma once

#include <string>
#include <vector>

#include "common/session/truth.h"
#include "host/lights/lights_file.h"

namespace lightcap::lights {

struct LampComparison {
  const session::TruthLamp* lamp = nullptr;
  int seen_by = 0;                     // truth probes whose lamps_seen holds the lamp
  const LightRecord* light = nullptr;  // the matched estimate; nullptr when missed
  double position_error_m = 0.0;
  std::optional<double> direction_error_deg, k2_relative_error, beam_angle_error_deg;
};

struct LightComparison {
  std::vector<LampComparison> lamps;             // truth order
  std::vector<const LightRecord*> false_lights;  // estimates no lamp claims
  int missed = 0;                                // lamps seen by ≥ 2 probes without an estimate
  // The table: a block per lamp, then a summary line.
  std::string ToText() const;
};

// Each lamp takes the nearest estimated position (closest pairs first, each used once) within max_distance_m.
// The result points into `lights` and `truth`: keep both alive while it is used.
LightComparison CompareLights(const std::vector<LightRecord>& lights, const session::Truth& truth,
                              double max_distance_m = 0.5);

}  // namespace lightcap::lights
