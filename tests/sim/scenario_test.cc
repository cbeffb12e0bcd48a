// Tests of scenario files: the shipped scenarios load, values convert as documented, bad files fail in one line.
#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tests/sim/sim_test_support.h"

namespace lightcap::sim {
namespace {

using testing::ErrorOf;
using testing::kSmallScenario;

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The 1-based line of the first occurrence of `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

std::string ParseError(const std::string& text) {
  return ErrorOf([&] { ParseScenario(text, "small.yaml"); });
}

std::string At(const std::string& text, const std::string& needle) {
  return "small.yaml:" + std::to_string(LineOf(text, needle)) + ": ";
}

TEST(Scenario, ShippedScenariosLoad) {
  const Scenario d = LoadScenario(testing::DefaultScenarioPath());
  EXPECT_EQ(d.name, "default-studio");
  ASSERT_TRUE(d.witness_ring.has_value());
  EXPECT_EQ(d.witness_ring->count, 6);
  EXPECT_EQ(d.lamps.size(), 4u);
  ASSERT_TRUE(d.probing && d.probing->path);
  EXPECT_EQ(d.probing->path->count, 30);
  const Scenario l = LoadScenario(testing::DefaultScenarioPath().parent_path() / "large.yaml");
  EXPECT_EQ(l.witness_ring->count, 16);
  EXPECT_EQ(l.lamps.size(), 50u);
  EXPECT_EQ(l.probing->path->count, 200);
}

TEST(Scenario, ValuesConvertAsDocumented) {
  const Scenario s = testing::SmallScenario();
  EXPECT_EQ(s.seed, 5u);
  EXPECT_EQ(s.start_time_ns, kDefaultStartTimeNs);
  ASSERT_EQ(s.lamps.size(), 2u);
  // beam = 60° full angle at 50 %: k1 = −k2/(2·(beam/2)²).
  const double half = 30.0 * std::numbers::pi / 180.0;
  EXPECT_DOUBLE_EQ(s.lamps[0].k1, -2000.0 / (2.0 * half * half));
  EXPECT_EQ(s.lamps[0].k2, 2000.0);
  EXPECT_NEAR((s.lamps[0].direction - (Eigen::Vector3d(0, 0, 1) - Eigen::Vector3d(1.8, -1.5, 3.0)).normalized()).norm(),
              0.0, 1e-15);
  EXPECT_EQ(s.lamps[1].k1, -3000.0);
  EXPECT_EQ(s.lamps[1].radius_m, 0.05);
  EXPECT_EQ(s.noise.clock_offset_ns, 20000.0);
  EXPECT_EQ(s.noise.pattern_px, 0.1);  // documented default
  EXPECT_EQ(*s.studio.radiometric_alpha, -0.05);
  EXPECT_NEAR(s.probe_max_field_angle_rad, 95.0 * std::numbers::pi / 180.0, 1e-15);
}

TEST(ScenarioErrors, UnknownKey) {
  const std::string text = Replace(kSmallScenario, "noise: {", "nosie: {");
  EXPECT_EQ(ParseError(text), At(text, "nosie:") +
                                  "nosie: unknown field 'nosie' (did you mean 'noise'? known: format, name, seed, "
                                  "start_time_ns, fps, heartbeat_interval_s, studio, witness_ring, placements, "
                                  "calibration, probing, hand_eye, rig_nominal_error, lamps, noise, probe_exposure, "
                                  "probe_environment, radiometric_alpha_known, probe_field_of_view_deg)");
}

TEST(ScenarioErrors, WrongType) {
  const std::string text = Replace(kSmallScenario, "fps: 10", "fps: fast");
  EXPECT_EQ(ParseError(text), "small.yaml:4: fps: expected a number, got 'fast'");
}

TEST(ScenarioErrors, BeamAngleOf180DegreesOrMore) {
  const std::string text = Replace(kSmallScenario, "beam_angle_deg: 60", "beam_angle_deg: 180");
  EXPECT_EQ(ParseError(text), At(text, "- {id: key") +
                                  "lamps[0].beam_angle_deg: must be in (0, 180) deg (full angle at 50 % of the "
                                  "peak), got 180");
}

TEST(ScenarioErrors, ZeroWitnessCameras) {
  const std::string zero = Replace(kSmallScenario, "count: 3", "count: 0");
  EXPECT_EQ(ParseError(zero), At(zero, "count: 0") + "witness_ring.count: must be in [1, 256], got 0");
  const std::size_t ring = std::string(kSmallScenario).find("witness_ring:");
  const std::size_t placements = std::string(kSmallScenario).find("placements:");
  std::string none = kSmallScenario;
  none.erase(ring, placements - ring);
  EXPECT_EQ(ParseError(none), At(none, "  cameras:") +
                                  "studio.cameras: no witness camera: add witness cameras to studio.cameras or a "
                                  "witness_ring");
}

TEST(ScenarioErrors, InlineStudioProblemsPointIntoTheScenario) {
  const std::string model = Replace(kSmallScenario, "model: kannala_brandt", "model: fishy");
  EXPECT_EQ(ParseError(model), At(model, "model: fishy") +
                                   "studio.cameras[1].intrinsics.model: unknown camera model 'fishy' (allowed: "
                                   "pinhole_brown_conrady, kannala_brandt, pinhole_rational)");
  const std::string key = Replace(kSmallScenario, "radiometric_alpha: -0.05", "radiometric_alfa: -0.05");
  EXPECT_EQ(ParseError(key).rfind(At(key, "radiometric_alfa") +
                                      "studio.radiometric_alfa: unknown field 'radiometric_alfa' (did you mean "
                                      "'radiometric_alpha'?",
                                  0),
            0u)
      << ParseError(key);
}

TEST(ScenarioErrors, CrossFieldRules) {
  const std::string unplaced = Replace(kSmallScenario, "{camera: film,", "{camera: flim,");
  EXPECT_EQ(ParseError(unplaced), At(unplaced, "    - id: film") +
                                      "studio.cameras[0]: camera 'film' needs a pose: give T_world_cam or a "
                                      "placements entry");
  const std::string no_falloff = Replace(kSmallScenario, ", k1: -3000, k2: 800", "");
  EXPECT_EQ(ParseError(no_falloff), At(no_falloff, "- {id: fill") +
                                        "lamps[1]: missing the fall-off: give k1 + k2, or peak_intensity + "
                                        "beam_angle_deg");
  const std::string both = Replace(kSmallScenario, "k1: -3000, k2: 800", "k1: -3000, k2: 800, beam_angle_deg: 40");
  EXPECT_EQ(ParseError(both), At(both, "- {id: fill") +
                                  "lamps[1]: give the fall-off as k1 + k2 or as peak_intensity + beam_angle_deg, not "
                                  "both");
  const std::string rig =
      Replace(kSmallScenario, "    T_rig_cam: {rotation_wxyz: [1, 0, 0, 0], translation_m: [0, 0, 0.15]}\n", "");
  EXPECT_EQ(ParseError(rig), At(rig, "  rig:") + "studio.rig: a simulated rig needs its true T_rig_cam");
}

TEST(ScenarioErrors, MissingFile) {
  EXPECT_EQ(ErrorOf([] { LoadScenario("no/such/scenario.yaml"); }),
            "no/such/scenario.yaml: cannot open file: No such file or directory");
}

}  // namespace
}  // namespace lightcap::sim
