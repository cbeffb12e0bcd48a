// lights.json: the writer's format and its refusal of non-finite numbers, the reader's errors, compare's matching.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>

#include "host/lights/light_compare.h"
#include "host/lights/lights_file.h"
#include "host/lights/probe_views.h"
#include "host/lights/synthetic_lights.h"
#include "tests/testing/test_support.h"

namespace lightcap::lights {
namespace {

TEST(LightsFile, WritesTheDocumentedKeysAndReadsBack) {
  const SyntheticLightScene s = MakeSyntheticLightScene(SyntheticSceneOptions{});
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
  ASSERT_FALSE(e.lights.empty());
  const std::filesystem::path path = testing::ScratchDir() / "lights.json";
  WriteLightsFile(e, LightsFileMeta{"probes/blobs.yaml", "out/probe_poses.yaml", "probe"}, path);
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "lightcap.lights/1");
  const nlohmann::json& l = j["lights"][0];
  for (const char* key :
       {"id", "position_m", "position_sigma_m", "direction", "direction_sigma_deg", "k1", "k2", "cutoff_half_angle_deg",
        "beam_angle_deg", "beam_angle_sigma_deg", "intensity_cd", "num_probes", "rms_residual", "num_gate_admitted",
        "ray_rms_deg", "ray_max_deg"})
    EXPECT_TRUE(l.contains(key)) << key;
  for (const char* key : {"gate_sigma", "match_angle_deg", "systematic_sigma_deg"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(l["intensity_cd"].is_null());
  EXPECT_NEAR(
      std::hypot(l["direction"][0].get<double>(), l["direction"][1].get<double>(), l["direction"][2].get<double>()),
      1.0, 1e-12);
  const std::vector<LightRecord> back = ReadLightsFile(path);
  ASSERT_EQ(back.size(), e.lights.size());
  EXPECT_EQ(back[0].id, e.lights[0].id);
  EXPECT_EQ(*back[0].k2, e.lights[0].falloff.k2);  // nlohmann writes doubles round-trip exactly
  std::filesystem::remove_all(path.parent_path());
}

TEST(LightsFile, RefusesANonFiniteNumber) {
  const SyntheticLightScene s = MakeSyntheticLightScene(SyntheticSceneOptions{});
  LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
  ASSERT_GE(e.lights.size(), 2u);
  e.lights[1].falloff.k1 = std::numeric_limits<double>::quiet_NaN();
  const std::filesystem::path path = testing::ScratchDir() / "lights.json";
  try {
    WriteLightsFile(e, LightsFileMeta{}, path);
    ADD_FAILURE() << "no exception";
  } catch (const std::logic_error& err) {
    EXPECT_EQ(std::string(err.what()), "lights.json: refusing to write a non-finite value at lights[1].k1");
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  std::filesystem::remove_all(path.parent_path());
}

TEST(LightsFile, ReaderNamesTheFileAndField) {
  const std::filesystem::path path = testing::ScratchDir() / "lights.json";
  std::ofstream(path) << R"({"format": "lightcap.lights/1", "lights": [{"id": "L00", "k2": "big"}]})";
  EXPECT_EQ(testing::ErrorOf([&] { ReadLightsFile(path); }),
            path.string() + ": lights[0].k2: expected a number or null");
  std::ofstream(path) << R"({"format": "lightcap.lights/2", "lights": []})";
  EXPECT_EQ(testing::ErrorOf([&] { ReadLightsFile(path); }),
            path.string() + ": format: 'lightcap.lights/2' is not lightcap.lights/1");
  std::filesystem::remove_all(path.parent_path());
}

// probe_poses.yaml is read strictly: a failed probe is listed, not used; a misspelt key or a covariance that is not
// symmetric names the file, line and field.
TEST(LightsFile, ProbePosesReaderIsStrict) {
  const std::filesystem::path path = testing::ScratchDir() / "probe_poses.yaml";
  const std::string head =
      "format: lightcap.probe_poses/1\nprobes:\n"
      "  - index: 0\n    status: failed\n    problem: \"rig seen by fewer than two cameras (w3)\"\n"
      "  - index: 1\n    status: registered\n"
      "    T_world_cam: {rotation_wxyz: [1, 0, 0, 0], translation_m: [0, 0, 1.5]}\n";
  std::string cov = "[";
  for (int i = 0; i < 36; ++i) cov += (i ? ", " : "") + std::string(i % 7 == 0 ? "1e-6" : "0");
  std::ofstream(path) << head << "    covariance: " << cov << "]\n";
  const ProbeViewList ok = ReadProbePosesFile(path);
  ASSERT_EQ(ok.views.size(), 1u);
  EXPECT_EQ(ok.views[0].probe_index, 1);
  EXPECT_EQ(ok.views[0].covariance(5, 5), 1e-6);
  ASSERT_EQ(ok.failed.size(), 1u);
  EXPECT_EQ(ok.failed[0], "probe 0: rig seen by fewer than two cameras (w3)");
  std::ofstream(path) << head << "    covariancee: " << cov << "]\n";
  EXPECT_NE(
      testing::ErrorOf([&] {
        ReadProbePosesFile(path);
      }).find(path.string() + ":9: probes[1].covariancee: unknown field 'covariancee' (did you mean 'covariance'?"),
      std::string::npos);
  std::string asym = "[1e-6, 1e-7";
  for (int i = 2; i < 36; ++i) asym += std::string(", ") + (i % 7 == 0 ? "1e-6" : "0");
  std::ofstream(path) << head << "    covariance: " << asym << "]\n";
  EXPECT_EQ(testing::ErrorOf([&] { ReadProbePosesFile(path); }),
            path.string() + ":9: probes[1].covariance: not symmetric");
  std::filesystem::remove_all(path.parent_path());
}

// compare: each lamp takes the nearest light once; a light far from every lamp is false; a lamp seen by 2 probes
// without a light is missed.
TEST(LightsFile, CompareMatchesByNearestPosition) {
  session::Truth truth;
  session::TruthLamp a, b;
  a.id = "a";
  a.position_m = {0, 0, 3};
  a.direction = -Eigen::Vector3d::UnitZ();
  a.k2 = 1000;
  a.k1 = -2000;
  b = a;
  b.id = "b";
  b.position_m = {2, 0, 3};
  truth.lamps = {a, b};
  session::TruthProbe p;
  p.lamps_seen = {"a", "b"};
  truth.probes = {p, p};
  LightRecord near_a;
  near_a.id = "L00";
  near_a.position_m = Eigen::Vector3d(0.003, 0, 3);
  near_a.direction = Eigen::Vector3d(0, std::sin(0.01), -std::cos(0.01));
  near_a.k2 = 1010;
  near_a.beam_angle_deg = a.BeamAngleRad() * 180 / M_PI + 0.2;
  LightRecord far;
  far.id = "L01";
  far.position_m = Eigen::Vector3d(5, 5, 3);
  const std::vector<LightRecord> lights = {near_a, far};  // the comparison points into it
  const LightComparison c = CompareLights(lights, truth);
  ASSERT_NE(c.lamps[0].light, nullptr);
  EXPECT_EQ(c.lamps[0].light->id, "L00");
  EXPECT_NEAR(c.lamps[0].position_error_m, 0.003, 1e-12);
  EXPECT_NEAR(*c.lamps[0].direction_error_deg, 0.01 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(*c.lamps[0].k2_relative_error, 0.01, 1e-12);
  EXPECT_NEAR(*c.lamps[0].beam_angle_error_deg, 0.2, 1e-9);
  EXPECT_EQ(c.lamps[1].light, nullptr);
  EXPECT_EQ(c.missed, 1);
  ASSERT_EQ(c.false_lights.size(), 1u);
  EXPECT_EQ(c.false_lights[0]->id, "L01");
  EXPECT_NE(c.ToText().find("found 1 of 2 lamps seen by >= 2 probes, 1 missed, 1 false lights"), std::string::npos)
      << c.ToText();
}

}  // namespace
}  // namespace lightcap::lights
