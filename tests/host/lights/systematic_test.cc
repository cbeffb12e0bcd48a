// Matching under a systematic pose error (issue 18 item 1): the default studio at features level, registered with
// studio.yaml's nominal T_rig_cam — the scenario's rig_nominal_error, 0.5° / 3 mm (default.yaml) and 2° / 10 mm,
// off the truth — as lightcap register does when hand-eye is skipped (true witness cameras, so the rig offset is
// the only error beyond the injected noise: 0.3 px markers, 0.1 px blob centroids).
//
// What is asserted is what the matching owes: exactly one light per lamp, no false light, every blob of a lamp in
// its light and in no other. The positions stay biased by the offset (tens of mm; its recovery is issue 18 item 2),
// so the test also checks that the bias is not hidden: every light is outside_model with the χ² problem, the
// systematic floor the matching estimated is > 0 and said in a warning. With the true T_rig_cam (a correct
// hand-eye) the floor is 0 and the result is the one-pass matching's, light for light.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>

#include "host/lights/light_estimator.h"
#include "tests/host/lights/lights_session.h"
#include "tests/testing/test_support.h"

namespace lightcap::lights {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct Offset {
  double rotation_deg;
  double translation_mm;
};

const testing::LightsSession& OffsetSession(const Offset& o) {
  static std::map<double, std::unique_ptr<testing::ScopedLightsSession>> sessions;
  std::unique_ptr<testing::ScopedLightsSession>& s = sessions[o.rotation_deg];
  if (!s) {
    const std::string name = "rig-offset-" + std::to_string(static_cast<int>(o.rotation_deg * 10));
    s = std::make_unique<testing::ScopedLightsSession>(testing::MakeLightsSession(
        "default.yaml", 1, name, [&](sim::Scenario* sc) {
          sc->rig_nominal_error.rotation_rad = o.rotation_deg / kRadToDeg;
          sc->rig_nominal_error.translation_m = o.translation_mm * 1e-3;
        }));
  }
  return s->session;
}

// One light per lamp, each holding every blob of its lamp and only those; no single-probe blob.
void ExpectOneLightPerLamp(const testing::LightsSession& s, const LightEstimates& e) {
  std::map<std::string, int> blobs_of_lamp;
  for (const session::TruthProbe& p : s.truth.probes)
    for (const std::string& lamp : p.blob_lamps) ++blobs_of_lamp[lamp];
  ASSERT_EQ(e.lights.size(), s.truth.lamps.size());
  EXPECT_TRUE(e.single_probe_lights.empty()) << e.single_probe_lights.size() << " single-probe blobs";
  std::map<std::string, int> light_of_lamp;
  for (const LightEstimate& l : e.lights) {
    ASSERT_FALSE(l.observations.empty()) << l.id;
    const std::string& lamp = testing::BlobLamp(s.truth, l.observations[0].probe_index, l.observations[0].blob_index);
    for (const LightObservation& o : l.observations)
      EXPECT_EQ(testing::BlobLamp(s.truth, o.probe_index, o.blob_index), lamp) << l.id << ": blobs of two lamps";
    EXPECT_TRUE(light_of_lamp.emplace(lamp, 1).second) << "lamp " << lamp << " is two lights";
    EXPECT_EQ(static_cast<int>(l.observations.size()), blobs_of_lamp[lamp]) << "lamp " << lamp << " lost blobs";
    EXPECT_EQ(l.num_gate_admitted, blobs_of_lamp[lamp]) << lamp;
  }
}

class RigOffset : public ::testing::TestWithParam<Offset> {};

TEST_P(RigOffset, FourLampsAreFourLightsAndTheBiasIsNotHidden) {
  const Offset o = GetParam();
  const testing::LightsSession& s = OffsetSession(o);
  // The knob: studio.yaml's T_rig_cam is off the truth by the injected rotation and translation.
  const Rigid3d err = s.truth.T_rig_cam.Inverse() * *s.studio.rig->T_rig_cam;
  EXPECT_NEAR(Eigen::AngleAxisd(err.rotation).angle() * kRadToDeg, o.rotation_deg, 1e-9);
  EXPECT_NEAR((s.studio.rig->T_rig_cam->translation - s.truth.T_rig_cam.translation).norm() * 1e3,
              o.translation_mm, 1e-9);

  int failed = 0;
  const ProbeViewList views = testing::RegisteredViews(s, &failed, /*nominal_rig_cam=*/true);
  ASSERT_EQ(failed, 0);
  const LightEstimates e = EstimateLights(s.probe_camera, views.views, s.blobs, s.studio.radiometric_alpha, {});
  ExpectOneLightPerLamp(s, e);

  // The floor the evidence gave: > 0, and no more than the offset can make a ray miss by (its rotation plus its
  // translation seen from 1 m, closer than any lamp is to a probe here).
  const double floor_deg = e.systematic_sigma_rad * kRadToDeg;
  std::printf("offset %.1f deg / %.0f mm: systematic floor %.3f deg per axis\n", o.rotation_deg, o.translation_mm,
              floor_deg);
  EXPECT_GT(floor_deg, 0.0);
  EXPECT_LT(floor_deg, o.rotation_deg + std::atan(o.translation_mm * 1e-3) * kRadToDeg);
  bool warned = false;
  for (const std::string& w : e.warnings) warned = warned || w.find("systematic pose error") != std::string::npos;
  EXPECT_TRUE(warned);
  for (const LightEstimate& l : e.lights) {
    const session::TruthLamp* lamp = nullptr;
    for (const session::TruthLamp& t : s.truth.lamps)
      if (lamp == nullptr || (t.position_m - l.triangulation.position_m).norm() <
                                 (lamp->position_m - l.triangulation.position_m).norm())
        lamp = &t;
    const double err_mm = (l.triangulation.position_m - lamp->position_m).norm() * 1e3;
    const double sigma_mm = std::sqrt(l.triangulation.covariance.trace()) * 1e3;
    std::printf("  %s = %-7s %2d rays, miss RMS %.3f deg (max %.3f), position off %.1f mm (sigma %.2f mm)\n",
                l.id.c_str(), lamp->id.c_str(), l.num_gate_admitted, l.triangulation.rms_deg,
                l.triangulation.max_miss_deg, err_mm, sigma_mm);
    // Biased beyond its σ (item 2 recovers the offset), and said so: never `ok` with a tiny σ.
    EXPECT_EQ(l.status, FalloffStatus::kOutsideModel) << l.id;
    bool chi2_problem = false;
    for (const std::string& p : l.problems) chi2_problem = chi2_problem || p.find("position: chi2") == 0;
    EXPECT_TRUE(chi2_problem) << l.id;
    // The spread reported is of the floor's size: ‖r‖'s RMS is √2·s for a per-axis s (1.3–1.6·s measured here).
    EXPECT_GT(l.triangulation.rms_deg, floor_deg) << l.id;
    EXPECT_LT(l.triangulation.rms_deg, 2 * std::sqrt(2.0) * floor_deg) << l.id;
  }
}

INSTANTIATE_TEST_SUITE_P(DefaultStudio, RigOffset, ::testing::Values(Offset{0.5, 3}, Offset{2.0, 10}),
                         [](const ::testing::TestParamInfo<Offset>& i) {
                           return "Rotation" + std::to_string(static_cast<int>(i.param.rotation_deg * 10)) + "ddeg";
                         });

// With the true T_rig_cam (a correct hand-eye) the exact model explains the misses: floor 0, and the two-pass
// matching gives the one-pass matching's lights (first_pass_angle_deg = 0), the same rays, the same positions.
TEST(RigOffsetMatching, CorrectHandEyeIsUnchanged) {
  const testing::LightsSession& s = OffsetSession({0.5, 3});
  int failed = 0;
  const ProbeViewList views = testing::RegisteredViews(s, &failed);
  ASSERT_EQ(failed, 0);
  EstimateOptions one_pass;
  one_pass.first_pass_angle_deg = 0;
  const LightEstimates e = EstimateLights(s.probe_camera, views.views, s.blobs, s.studio.radiometric_alpha, {});
  const LightEstimates b = EstimateLights(s.probe_camera, views.views, s.blobs, s.studio.radiometric_alpha, one_pass);
  EXPECT_EQ(e.systematic_sigma_rad, 0.0);
  EXPECT_EQ(b.systematic_sigma_rad, 0.0);
  ExpectOneLightPerLamp(s, e);
  ASSERT_EQ(e.lights.size(), b.lights.size());
  for (std::size_t i = 0; i < e.lights.size(); ++i) {
    EXPECT_EQ(e.lights[i].status, FalloffStatus::kOk) << e.lights[i].id;
    EXPECT_EQ(e.lights[i].triangulation.rays, b.lights[i].triangulation.rays) << e.lights[i].id;
    // Same rays, same exact-model weights: the same point to the solver's tolerance, far below 0.01 σ.
    const Eigen::Vector3d d = e.lights[i].triangulation.position_m - b.lights[i].triangulation.position_m;
    EXPECT_LT(d.norm(), 0.01 * std::sqrt(b.lights[i].triangulation.covariance.trace())) << e.lights[i].id;
  }
}

// lightcap estimate --no-refine-rig on the 0.5° session (the reproduction, poses from out/probe_poses.yaml;
// without the flag the rig offset is refined, rig_offset_test.cc): four lights, each `outside_model`, the gate's
// figures in lights.json and on stdout; a --match-angle beyond 10° is bad input.
TEST(RigOffsetMatching, EstimateCliReportsTheGate) {
  const testing::LightsSession& s = OffsetSession({0.5, 3});
  int failed = 0;
  testing::RegisteredViews(s, &failed, /*nominal_rig_cam=*/true);
  const std::string cli = std::string(LIGHTCAP_CLI_PATH) + " estimate --no-refine-rig " + s.dir.string();
  const std::filesystem::path out = s.dir / "out" / "cli_lights.json";
  lightcap::testing::CommandResult r = lightcap::testing::RunCommand(cli + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;  // lights not ok
  EXPECT_NE(r.out.find("4 lights (4 not ok), 0 single-probe blobs"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("systematic floor"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("; gate 29 rays, miss RMS"), std::string::npos) << r.out;
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["match_angle_deg"], 1.0);
  EXPECT_GT(j["systematic_sigma_deg"].get<double>(), 0.0);
  for (const nlohmann::json& l : j["lights"]) {
    EXPECT_EQ(l["num_gate_admitted"].get<int>(), l["num_probes"].get<int>() + l["num_rejected"].get<int>());
    EXPECT_GE(l["ray_max_deg"].get<double>(), l["ray_rms_deg"].get<double>());
  }
  r = lightcap::testing::RunCommand(cli + " --match-angle 11 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--match-angle"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lightcap::lights
