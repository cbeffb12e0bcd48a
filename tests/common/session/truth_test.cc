// Tests of truth/truth.yaml (bit-exact round trip) and the spot light model of DESIGN §2.5.
#include "common/session/truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "common/base/error.h"

namespace lightcap::session {
namespace {

Truth ExampleTruth() {
  Truth t;
  t.scenario = "default.yaml";
  t.seed = 42;
  TruthCamera w;
  w.id = "w0";
  w.unit_id = "edge-w0";
  w.intrinsics.model = PinholeBrownConrady{};
  w.intrinsics.width = 1920;
  w.intrinsics.height = 1080;
  w.intrinsics.params = {1150.1, 1150.2, 959.5, 539.5, -0.12, 0.05, 1e-4, -1e-4, -0.01};
  w.T_world_cam = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.1, -2.0, 0.3), {3.0, 1.0 / 3.0, 2.5});
  w.clock_offset_ns = -1234;
  TruthCamera p;
  p.id = "probe";
  p.role = CameraRole::kProbe;
  p.intrinsics.model = KannalaBrandt{};
  p.intrinsics.width = 6000;
  p.intrinsics.height = 4000;
  p.intrinsics.params = {1160, 1160, 2999.5, 1999.5, 0.02, -0.004, 0.0005, -0.00005};
  t.cameras = {w, p};
  t.pattern = {PatternKind::kAsymmetricCircles, 11, 4, 0.1, 0.07};
  t.T_rig_cam = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.01, 0.02, 0.03), {0, 0, 0.15});
  t.radiometric_alpha = -0.05;
  t.views.push_back({0, 1700000001000000000, true, Rigid3d(), {"w0"}});
  t.views.push_back({1,
                     1700000001500000000,
                     false,
                     Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(1, 2, 3), {0.1, 0.2, 1.3}),
                     {}});
  TruthProbe probe;
  probe.capture_timestamp_ns = 1700000023000000000;
  probe.window_begin_ns = 1700000022500000000;
  probe.window_end_ns = 1700000023500000000;
  probe.T_world_probe = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.05, 0, 1), {1, 2, 1.5});
  probe.T_world_rig = probe.T_world_probe * t.T_rig_cam.Inverse();
  probe.rig_seen_by = {"w0"};
  probe.lamps_seen = {"key"};
  probe.blob_lamps = {"key"};
  t.probes = {probe};
  t.lamps.push_back({"key", {2.8, -2.2, 3.6}, Eigen::Vector3d(-1, 1, -1).normalized(), -3000.0, 2000.0, 0.1});
  return t;
}

// Bit-identical, up to the sign of the quaternion (the file holds w ≥ 0).
void ExpectSamePose(const Rigid3d& a, const Rigid3d& b) {
  const double sign = a.rotation.w() * b.rotation.w() < 0 ? -1.0 : 1.0;
  EXPECT_EQ(a.rotation.coeffs(), sign * b.rotation.coeffs());
  EXPECT_EQ(a.translation, b.translation);
}

TEST(Truth, RoundTripsEveryValue) {
  const Truth t = ExampleTruth();
  const std::string text = TruthToYaml(t);
  const Truth back = ParseTruth(text, "truth.yaml");
  EXPECT_EQ(back.scenario, t.scenario);
  EXPECT_EQ(back.seed, 42u);
  ASSERT_EQ(back.cameras.size(), 2u);
  EXPECT_EQ(back.cameras[0].intrinsics.params, t.cameras[0].intrinsics.params);
  ExpectSamePose(*back.cameras[0].T_world_cam, *t.cameras[0].T_world_cam);
  EXPECT_EQ(back.cameras[0].clock_offset_ns, -1234);
  EXPECT_EQ(back.cameras[0].unit_id, "edge-w0");
  EXPECT_FALSE(back.cameras[1].T_world_cam.has_value());
  EXPECT_EQ(back.pattern.circle_diameter_m, 0.07);
  ExpectSamePose(back.T_rig_cam, t.T_rig_cam);
  EXPECT_EQ(back.radiometric_alpha, -0.05);
  ASSERT_EQ(back.views.size(), 2u);
  EXPECT_TRUE(back.views[0].floor);
  EXPECT_EQ(back.views[0].seen_by, std::vector<std::string>{"w0"});
  ExpectSamePose(back.views[1].T_world_pattern, t.views[1].T_world_pattern);
  ASSERT_EQ(back.probes.size(), 1u);
  EXPECT_EQ(back.probes[0].window_end_ns, 1700000023500000000);
  EXPECT_EQ(back.probes[0].blob_lamps, std::vector<std::string>{"key"});
  ASSERT_EQ(back.lamps.size(), 1u);
  EXPECT_EQ(back.lamps[0].position_m, t.lamps[0].position_m);
  EXPECT_EQ(back.lamps[0].k1, -3000.0);
  EXPECT_LE((back.lamps[0].direction - t.lamps[0].direction).norm(), 2 * std::numeric_limits<double>::epsilon());
  EXPECT_EQ(TruthToYaml(back), text);
}

TEST(Truth, LampModelMatchesDesign) {
  TruthLamp lamp;
  lamp.k2 = 1500.0;
  const double beam = 50.0 * std::numbers::pi / 180.0;
  lamp.k1 = TruthLamp::K1FromBeamAngle(lamp.k2, beam);
  // Full angle at 50 %: I(beam/2) = k2/2.
  EXPECT_NEAR(lamp.Intensity(0.5 * beam), 0.5 * lamp.k2, 1e-12 * lamp.k2);
  EXPECT_NEAR(lamp.BeamAngleRad(), beam, 1e-15);
  EXPECT_NEAR(lamp.CutoffHalfAngleRad(), std::sqrt(2.0) * 0.5 * beam, 1e-15);
  EXPECT_EQ(lamp.Intensity(lamp.CutoffHalfAngleRad() * 1.01), 0.0);
  EXPECT_EQ(lamp.Intensity(0.0), lamp.k2);
}

TEST(Truth, ErrorsNameTheField) {
  Truth t = ExampleTruth();
  std::string text = TruthToYaml(t);
  text.replace(text.find("k1: -3000"), 9, "k1: 3000");
  try {
    ParseTruth(text, "truth.yaml");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lamps[0].k1: must be < 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lightcap::session
