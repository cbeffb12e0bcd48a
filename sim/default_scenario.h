// The default scenario (sim/scenarios/default.yaml) built into the program, so `lightcap demo` runs from any folder.
#pragma once

#include <string_view>

namespace lightcap::sim {

// The text of sim/scenarios/default.yaml as it was when this program was built.
std::string_view DefaultScenarioText();
inline constexpr char kDefaultScenarioFileName[] = "default.yaml";

}  // namespace lightcap::sim
