// Tests of the simulator's hand-eye phase: scenario section, generated stations, the log's phase records and
// frames, handeye/ files against the probe's Kannala–Brandt model (OpenCV's fisheye), the nominal T_rig_cam.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "common/geometry/rotation.h"
#include "common/session/handeye_files.h"
#include "common/session/probe_files.h"
#include "common/session/session_log.h"
#include "common/session/truth.h"
#include "sim/observation.h"
#include "sim/session_writer.h"
#include "sim/studio_generator.h"
#include "tests/sim/sim_test_support.h"

namespace lightcap::sim {
namespace {

// Noise-free projections agree with OpenCV's fisheye model to rounding (~1e-12 px at 6000 px); 1e-8 px leaves
// margin for OpenCV's float-free but differently ordered arithmetic and still catches a wrong pose (≫ 1e-3 px).
constexpr double kProjectionTolerancePx = 1e-8;

class NoiseFreeHandEye : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(testing::WriteNoiseFreeDefaultSession("lightcap-test-sim-hand-eye-"));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static session::SessionPaths Paths() { return session::SessionPaths(*dir_); }
  static std::filesystem::path* dir_;
};
std::filesystem::path* NoiseFreeHandEye::dir_ = nullptr;

TEST(HandEyeScenario, DefaultStationsSeeThePatternAndAreSeen) {
  const Scenario s = LoadScenario(testing::DefaultScenarioPath());
  ASSERT_TRUE(s.hand_eye.has_value());
  const GeneratedStudio g = GenerateStudio(s);
  EXPECT_TRUE(g.warnings.empty()) << g.warnings.front();
  ASSERT_TRUE(g.truth.hand_eye.has_value());
  const session::TruthHandEye& h = *g.truth.hand_eye;
  EXPECT_GE(h.pattern_seen_by.size(), 2u);
  ASSERT_EQ(h.stations.size(), 8u);
  // Upright: the pattern's y axis (rows) points down.
  EXPECT_NEAR((h.T_world_pattern.rotation * Eigen::Vector3d::UnitY()).z(), -1.0, 1e-12);
  const Eigen::Vector3d centre = h.T_world_pattern * Eigen::Vector3d(0.35, 0.5, 0.0);
  for (std::size_t i = 0; i < h.stations.size(); ++i) {
    const session::TruthProbe& st = h.stations[i];
    EXPECT_TRUE(h.probe_sees_pattern[i]) << "station " << i;
    EXPECT_GE(st.rig_seen_by.size(), 2u) << "station " << i;
    const double d = (st.T_world_probe.translation - centre).norm();
    EXPECT_GE(d, 0.6 - 1e-9) << "station " << i;
    EXPECT_LE(d, 1.5 + 1e-9) << "station " << i;
    const Rigid3d composed = st.T_world_rig * g.truth.T_rig_cam;
    EXPECT_LT((composed.translation - st.T_world_probe.translation).norm(), 1e-12);
    EXPECT_GT(st.window_begin_ns, g.timeline.probing_end_ns);
  }
}

TEST(HandEyeScenario, BadSectionsGiveOneLineErrors) {
  const std::string base = testing::kSmallScenario;
  const auto error = [&](const std::string& section) {
    return testing::ErrorOf([&] { ParseScenario(base + section, "small.yaml"); });
  };
  const int line = static_cast<int>(std::count(base.begin(), base.end(), '\n')) + 1;
  EXPECT_EQ(error("hand_eye: {window_s: 1}\n"),
            "small.yaml:" + std::to_string(line) +
                ": hand_eye: no station: give stations (a generator with count > 0) or poses");
  EXPECT_EQ(error("hand_eye:\n  stations: {count: 3, distance_m: [1.5, 0.6]}\n"),
            "small.yaml:" + std::to_string(line + 1) +
                ": hand_eye.stations.distance_m: expected [min, max] with 0 < min ≤ max");
  EXPECT_EQ(error("hand_eye:\n  stations: {count: 3, spacing: 1}\n")
                .rfind("small.yaml:" + std::to_string(line + 1) + ": hand_eye.stations", 0),
            0u);
  EXPECT_EQ(error("rig_nominal_error: {rotation_deg: -1}\n")
                .rfind("small.yaml:" + std::to_string(line) + ": rig_nominal_error.rotation_deg: ", 0),
            0u);
}

TEST(HandEyeScenario, ExplicitPatternPoseAndStationsAreUsedAsGiven) {
  const Scenario s =
      ParseScenario(std::string(testing::kSmallScenario) +
                        "hand_eye:\n"
                        "  pattern_pose: {rotation_wxyz: [0.5, -0.5, -0.5, 0.5], translation_m: [0.3, 0, 1.7]}\n"
                        "  poses:\n"
                        "    - {rotation_wxyz: [0.5, -0.5, 0.5, -0.5], translation_m: [-0.8, -0.35, 1.2]}\n"
                        "  window_s: 0.5\n"
                        "  transit_s: 0\n",
                    "small.yaml");
  ASSERT_TRUE(s.hand_eye.has_value());
  const GeneratedStudio g = GenerateStudio(s);
  ASSERT_TRUE(g.truth.hand_eye.has_value());
  const session::TruthHandEye& h = *g.truth.hand_eye;
  EXPECT_EQ(h.T_world_pattern.translation, Eigen::Vector3d(0.3, 0, 1.7));
  ASSERT_EQ(h.stations.size(), 1u);
  EXPECT_EQ(h.stations[0].T_world_probe.translation, Eigen::Vector3d(-0.8, -0.35, 1.2));
  EXPECT_EQ(h.stations[0].window_end_ns - h.stations[0].window_begin_ns, 500000000);
  EXPECT_EQ(h.end_ns, h.stations[0].window_end_ns + 500000000);
  EXPECT_EQ(g.timeline.end_ns, h.end_ns);
}

TEST(HandEyeScenario, NominalTRigCamIsOffByTheConfiguredError) {
  const Scenario s = LoadScenario(testing::DefaultScenarioPath());
  const GeneratedStudio g = GenerateStudio(s);
  const Studio studio = HostStudio(s, g.truth);
  ASSERT_TRUE(studio.rig && studio.rig->T_rig_cam);
  const Rigid3d nominal = *studio.rig->T_rig_cam;
  const double angle = nominal.rotation.angularDistance(g.truth.T_rig_cam.rotation);
  EXPECT_NEAR(angle, 0.5 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR((nominal.translation - g.truth.T_rig_cam.translation).norm(), 0.003, 1e-12);
  // Deterministic: another seed gives the same CAD value.
  Scenario other = s;
  other.seed = 99;
  const Rigid3d nominal_other = *HostStudio(other, g.truth).rig->T_rig_cam;
  EXPECT_EQ(nominal_other.translation, nominal.translation);
}

TEST_F(NoiseFreeHandEye, LogHoldsThePhaseStationsAndPatternFrames) {
  const session::Truth truth = session::ReadTruth(Paths().TruthYaml());
  ASSERT_TRUE(truth.hand_eye.has_value());
  const session::TruthHandEye& h = *truth.hand_eye;
  session::SessionLogReader reader(Paths());
  v1::SessionRecord record;
  int begins = 0, ends = 0;
  bool inside = false;
  std::vector<uint32_t> stations;
  std::map<std::string, int> pattern_frames;  // unit → frames with the pattern in the phase
  int marker_frames = 0;
  while (reader.Next(&record)) {
    if (record.has_phase() && record.phase().phase() == v1::PHASE_HAND_EYE) {
      (record.phase().begin() ? begins : ends)++;
      inside = record.phase().begin();
      continue;
    }
    if (record.has_probe_capture() && record.probe_capture().purpose() == v1::CAPTURE_HAND_EYE) {
      EXPECT_TRUE(inside);
      const uint32_t index = record.probe_capture().probe_index();
      ASSERT_LT(index, h.stations.size());
      EXPECT_EQ(record.probe_capture().capture_timestamp_ns(), h.stations[index].capture_timestamp_ns);
      stations.push_back(index);
    }
    if (inside && record.has_envelope() && record.envelope().has_features()) {
      const v1::FeatureFrame& f = record.envelope().features();
      marker_frames += f.markers_size() > 0;
      if (!f.has_pattern()) continue;
      const std::string& unit = record.envelope().header().unit_id();
      const session::TruthCamera* cam = nullptr;
      for (const session::TruthCamera& c : truth.cameras) cam = c.unit_id == unit ? &c : cam;
      ASSERT_NE(cam, nullptr);
      EXPECT_NE(std::find(h.pattern_seen_by.begin(), h.pattern_seen_by.end(), cam->id), h.pattern_seen_by.end());
      const auto expected = ObservePattern(cam->intrinsics, *cam->T_world_cam, truth.pattern, h.T_world_pattern,
                                           75.0 * std::numbers::pi / 180.0);
      ASSERT_TRUE(expected.has_value());
      ASSERT_EQ(f.pattern().xy_size(), 2 * static_cast<int>(expected->size()));
      for (std::size_t k = 0; k < expected->size(); ++k) {
        EXPECT_EQ(f.pattern().xy(2 * static_cast<int>(k)), (*expected)[k].x());
        EXPECT_EQ(f.pattern().xy(2 * static_cast<int>(k) + 1), (*expected)[k].y());
      }
      ++pattern_frames[cam->id];
    }
  }
  EXPECT_EQ(begins, 1);
  EXPECT_EQ(ends, 1);
  EXPECT_EQ(stations, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(pattern_frames.size(), h.pattern_seen_by.size());
  // Every frame of the phase (still and in transit) of every witness has markers somewhere in view.
  EXPECT_GT(marker_frames, 8 * 10);
}

TEST_F(NoiseFreeHandEye, PatternPointsEqualOpenCvFisheyeProjection) {
  const session::Truth truth = session::ReadTruth(Paths().TruthYaml());
  const session::HandEyePoints points = session::ReadHandEyePoints(Paths().HandEyePointsYaml(), 44);
  const session::ProbeCaptures captures = session::ReadProbeCaptures(Paths().HandEyeCapturesYaml());
  const session::TruthCamera* probe = truth.FindCamera(points.camera_id);
  ASSERT_NE(probe, nullptr);
  ASSERT_EQ(captures.captures.size(), truth.hand_eye->stations.size());
  ASSERT_EQ(points.captures.size(), truth.hand_eye->stations.size());
  const std::vector<double>& k = probe->intrinsics.params;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(4, 1) << k[4], k[5], k[6], k[7]);
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : truth.pattern.ObjectPoints()) object.emplace_back(p.x(), p.y(), p.z());
  for (const session::HandEyeCapturePoints& c : points.captures) {
    const session::TruthProbe& st = truth.hand_eye->stations[static_cast<std::size_t>(c.index)];
    EXPECT_EQ(captures.captures[static_cast<std::size_t>(c.index)].capture_timestamp_ns, st.capture_timestamp_ns);
    const Rigid3d T_probe_pattern = st.T_world_probe.Inverse() * truth.hand_eye->T_world_pattern;
    const Eigen::Vector3d aa = QuaternionToAngleAxis(T_probe_pattern.rotation);
    const cv::Vec3d rvec(aa.x(), aa.y(), aa.z());
    const cv::Vec3d tvec(T_probe_pattern.translation.x(), T_probe_pattern.translation.y(),
                         T_probe_pattern.translation.z());
    std::vector<cv::Point2d> projected;
    cv::fisheye::projectPoints(object, projected, rvec, tvec, K, D);
    ASSERT_EQ(c.points.size(), projected.size());
    for (std::size_t i = 0; i < projected.size(); ++i) {
      EXPECT_EQ(c.point_ids[i], static_cast<int>(i));
      EXPECT_NEAR(c.points[i].x(), projected[i].x, kProjectionTolerancePx) << "station " << c.index;
      EXPECT_NEAR(c.points[i].y(), projected[i].y, kProjectionTolerancePx) << "station " << c.index;
    }
  }
}

// Images level: the probe's 8-bit view of the board at every station, dark at the projected circle centres and
// bright half-way between two circles of a row (0.1 m from every centre, the circles' radius is 0.035 m). The
// rendered print is 0.03 linear (~48 DN in sRGB) and the board 0.8 (~231 DN): 100 DN apart leaves room for the
// anti-aliasing of a 5 px circle's centre pixel and still fails for a board drawn in the wrong place.
TEST(HandEyeImages, ProbeImagesShowTheBoardWhereTheTruthPutsIt) {
  Scenario s = testing::SmallScenario();
  HandEyePlan plan;
  plan.stations = HandEyeStationGenerator{};
  plan.stations->count = 2;
  s.hand_eye = plan;
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  SimulationOptions options;
  options.level = session::SimulationLevel::kImages;
  WriteSession(s, options, dir);
  const session::Truth truth = session::ReadTruth(dir / "truth" / "truth.yaml");
  const session::TruthCamera* probe = truth.FindCamera("probe");
  ASSERT_TRUE(truth.hand_eye.has_value());
  EXPECT_FALSE(std::filesystem::exists(session::SessionPaths(dir).HandEyePointsYaml()));
  const CalibrationPattern& pattern = truth.pattern;
  int checked = 0;
  for (const session::TruthProbe& st : truth.hand_eye->stations) {
    const cv::Mat image =
        cv::imread((dir / session::SessionPaths::RelativeHandEyeImage(st.index)).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << "station " << st.index;
    EXPECT_EQ(image.cols, probe->intrinsics.width);
    EXPECT_EQ(image.rows, probe->intrinsics.height);
    if (!truth.hand_eye->probe_sees_pattern[static_cast<std::size_t>(st.index)]) continue;
    const Rigid3d T_probe_pattern = st.T_world_probe.Inverse() * truth.hand_eye->T_world_pattern;
    const auto grey = [&](const Eigen::Vector3d& p_pattern) {
      const std::optional<Eigen::Vector2d> uv = Project(probe->intrinsics, T_probe_pattern * p_pattern);
      return uv ? static_cast<int>(
                      image.at<uint8_t>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x()))))
                : -1;
    };
    for (int i = 0; i < pattern.rows; ++i) {
      for (int j = 0; j + 1 < pattern.cols; ++j) {
        const Eigen::Vector3d centre((2 * j + i % 2) * pattern.spacing_m, i * pattern.spacing_m, 0.0);
        const int dark = grey(centre);
        const int bright = grey(centre + Eigen::Vector3d(pattern.spacing_m, 0, 0));
        EXPECT_LT(dark + 100, bright) << "station " << st.index << " point (" << i << ", " << j << ")";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace lightcap::sim
