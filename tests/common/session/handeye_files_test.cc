// Tests of handeye/pattern_points.yaml and of the truth's hand-eye section: exact round trips, one-line errors.
#include "common/session/handeye_files.h"

#include <gtest/gtest.h>

#include "common/base/error.h"
#include "common/session/truth.h"
#include "tests/testing/test_support.h"

namespace lightcap::session {
namespace {

using testing::ErrorOf;

HandEyePoints Example() {
  HandEyePoints p;
  p.camera_id = "probe";
  p.captures.push_back({0, {{1234.5678901234567, 2000.1}, {1.0 / 3.0, 7.0}}, {0, 1}, 0.2});
  p.captures.push_back({3, {{10.25, 20.5}}, {43}, 0.0});
  return p;
}

TEST(HandEyePoints, RoundTripsExactly) {
  const HandEyePoints p = Example();
  const std::string text = HandEyePointsToYaml(p);
  const HandEyePoints back = ParseHandEyePoints(text, "pattern_points.yaml", 44);
  EXPECT_EQ(back.camera_id, "probe");
  ASSERT_EQ(back.captures.size(), 2u);
  EXPECT_EQ(back.captures[0].points, p.captures[0].points);  // 17 digits: bit-identical
  EXPECT_EQ(back.captures[1].index, 3);
  EXPECT_EQ(back.captures[1].point_ids, std::vector<int>{43});
  EXPECT_EQ(back.captures[0].sigma_px, 0.2);
  EXPECT_EQ(HandEyePointsToYaml(back), text);
}

TEST(HandEyePoints, BadFilesGiveOneLineErrors) {
  const std::string head = "format: lightcap.handeye_points/1\ncamera: probe\ncaptures:\n";
  const auto error = [&](const std::string& body) {
    return ErrorOf([&] { ParseHandEyePoints(head + body, "h.yaml", 44); });
  };
  EXPECT_EQ(error("  - {index: 0, points: [[1, 2], [3, 4]], point_ids: [0], sigma_px: 0.1}\n"),
            "h.yaml:4: captures[0].point_ids: has 1 entries for 2 points");
  EXPECT_EQ(error("  - {index: 0, points: [[1, 2], [3, 4]], point_ids: [5, 5], sigma_px: 0.1}\n"),
            "h.yaml:4: captures[0].point_ids[1]: point id 5 is repeated");
  EXPECT_EQ(error("  - {index: 0, points: [[1, 2]], point_ids: [44], sigma_px: 0.1}\n")
                .rfind("h.yaml:4: captures[0].point_ids[0]: ", 0),
            0u);
  EXPECT_EQ(error("  - {index: 2, points: [], point_ids: [], sigma_px: 0.1}\n"
                  "  - {index: 1, points: [], point_ids: [], sigma_px: 0.1}\n"),
            "h.yaml:5: captures[1].index: expected an index above 2 (entries in increasing station order)");
  EXPECT_EQ(error("  - {index: 0, points: [[1, 2, 3]], point_ids: [0], sigma_px: 0.1}\n")
                .rfind("h.yaml:4: captures[0].points[0]: ", 0),
            0u);
  EXPECT_EQ(error("  - {index: 0, points: [], point_ids: [], sigma_px: -1}\n"),
            "h.yaml:4: captures[0].sigma_px: must be ≥ 0 px, got -1");
  EXPECT_EQ(error("  - {index: 0, points: [], point_ids: [], sigma_px: 1, extra: 2}\n").find("h.yaml:4: captures[0]"),
            0u);
  const std::string one_line = error("  - {index: 0, points: [], point_ids: [], sigma_px: 1, extra: 2}\n");
  EXPECT_EQ(one_line.find('\n'), std::string::npos) << one_line;
}

TEST(HandEyeTruth, RoundTripsEveryValue) {
  Truth t;
  t.scenario = "s.yaml";
  t.pattern = CalibrationPattern{};
  t.pattern.kind = PatternKind::kAsymmetricCircles;
  t.pattern.rows = 11;
  t.pattern.cols = 4;
  t.pattern.spacing_m = 0.1;
  t.pattern.circle_diameter_m = 0.07;
  TruthHandEye h;
  h.begin_ns = 1700000100000000000;
  h.end_ns = 1700000116500000000;
  h.T_world_pattern = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(1.2, -0.3, 0.1), {0.1, -0.2, 1.2});
  h.pattern_seen_by = {"w0", "w3"};
  TruthProbe station;
  station.index = 0;
  station.capture_timestamp_ns = 1700000100500000000;
  station.window_begin_ns = 1700000100000000000;
  station.window_end_ns = 1700000101000000000;
  station.T_world_probe = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.3, 1.5, 0.2), {1.0, 0.5, 1.1});
  station.T_world_rig = station.T_world_probe * Rigid3d(Eigen::Quaterniond::Identity(), {0, 0, -0.15});
  station.rig_seen_by = {"w0", "w1"};
  h.stations = {station, station};
  h.stations[1].index = 1;
  h.probe_sees_pattern = {true, false};
  t.hand_eye = h;
  const std::string text = TruthToYaml(t);
  const Truth back = ParseTruth(text, "truth.yaml");
  ASSERT_TRUE(back.hand_eye.has_value());
  EXPECT_EQ(back.hand_eye->begin_ns, h.begin_ns);
  EXPECT_EQ(back.hand_eye->end_ns, h.end_ns);
  EXPECT_EQ(back.hand_eye->pattern_seen_by, h.pattern_seen_by);
  ASSERT_EQ(back.hand_eye->stations.size(), 2u);
  EXPECT_EQ(back.hand_eye->stations[1].rig_seen_by, station.rig_seen_by);
  EXPECT_EQ(back.hand_eye->stations[0].T_world_probe.translation, station.T_world_probe.translation);
  EXPECT_EQ(back.hand_eye->probe_sees_pattern, h.probe_sees_pattern);
  EXPECT_EQ(TruthToYaml(back), text);
  // A station holds no lamp fields.
  const std::size_t at = text.find("hand_eye:");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(text.find("lamps_seen", at), std::string::npos);
}

}  // namespace
}  // namespace lightcap::session
