// Calibration input from a live session where units missed views (issue 23): the simulated default studio's log
// with some units' calibration frames taken out, as a unit that joined late, restarted or never connected leaves it.
// ReadSessionObservations must say which camera missed which views, keep a camera that saw some, leave out one that
// saw none because its unit was away, and place the world with the cameras that saw the floor view — or explain in
// one line who missed it.
#include <gtest/gtest.h>

#include <functional>
#include <map>

#include "common/session/session_log.h"
#include "host/calib/session_input.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

// The default studio, calibration phase only (40 views), at features level.
class MissingViewsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::ScratchDir();
    sim::Scenario s = sim::LoadScenario(testing::SourceDir() / "sim/scenarios/default.yaml");
    s.probing.reset();
    s.hand_eye.reset();
    s.calibration.generate->count = 39;  // + the floor view
    sim::SimulationOptions options;
    options.replace_existing = true;
    sim::WriteSession(s, options, dir_);
  }

  // Rewrites the log without the calibration-phase FeatureFrames for which drop(unit, view) is true; view k is
  // the unit's k-th frame of the phase (every unit sends one per view, docs/formats.md "Calibration phase").
  // `strip_pattern`: keep such frames but without their pattern (the unit looked, the pattern was not in view).
  void Rewrite(const std::function<bool(const std::string&, int)>& drop, bool strip_pattern = false) {
    Edit([&](const std::string& unit, int view, v1::FeatureFrame* frame) {
      if (!drop(unit, view)) return true;
      frame->clear_pattern();
      return strip_pattern;
    });
  }

  // Rewrites the log, handing each calibration-phase FeatureFrame to edit(unit, k, frame), k as for Rewrite; a
  // frame for which edit returns false is left out.
  void Edit(const std::function<bool(const std::string&, int, v1::FeatureFrame*)>& edit) {
    const session::SessionPaths paths(dir_);
    std::vector<v1::SessionRecord> records;
    {
      session::SessionLogReader reader(paths);
      v1::SessionRecord r;
      while (reader.Next(&r)) records.push_back(r);
    }
    std::filesystem::remove(paths.FeaturesLog());
    session::SessionLogWriter writer(paths.FeaturesLog());
    std::map<std::string, int> view_of;
    bool calibration = false;
    for (v1::SessionRecord& r : records) {
      if (r.has_phase() && r.phase().phase() == v1::PHASE_CALIBRATION) calibration = r.phase().begin();
      if (calibration && r.has_envelope() && r.envelope().has_features()) {
        const std::string& unit = r.envelope().header().unit_id();
        if (!edit(unit, view_of[unit]++, r.mutable_envelope()->mutable_features())) continue;
      }
      writer.Append(r);
    }
    writer.Close();
  }

  CalibrationData Read(SessionInputReport* report) {
    const session::SessionPaths paths(dir_);
    return ReadSessionObservations(paths, session::ReadSessionStudio(paths), {}, report);
  }

  static const ViewCoverage& CoverageOf(const CalibrationData& d, const std::string& id) {
    for (const ViewCoverage& c : d.coverage)
      if (c.camera_id == id) return c;
    throw std::runtime_error("no coverage for " + id);
  }

  std::filesystem::path dir_;
};

TEST_F(MissingViewsTest, ACompleteSessionMissesNothing) {
  SessionInputReport report;
  const CalibrationData d = Read(&report);
  EXPECT_EQ(d.NumViews(), 40);
  EXPECT_EQ(d.NumCameras(), 7);
  EXPECT_TRUE(report.missing.empty()) << report.missing;
  EXPECT_TRUE(d.left_out.empty());
  for (const ViewCoverage& c : d.coverage) EXPECT_TRUE(c.no_frame.empty()) << c.camera_id;
  ASSERT_TRUE(d.world_reference.has_value());
  EXPECT_EQ(d.world_reference->view, 0);
}

TEST_F(MissingViewsTest, AUnitThatJoinedLateIsCalibratedFromTheViewsItSawAndItsMissingViewsAreListed) {
  Rewrite([](const std::string& unit, int view) { return unit == "edge-w3" && view < 10; });
  SessionInputReport report;
  const CalibrationData d = Read(&report);
  EXPECT_EQ(d.NumViews(), 40);
  EXPECT_EQ(d.NumCameras(), 7);  // w3 is still calibrated
  const ViewCoverage& w3 = CoverageOf(d, "w3");
  EXPECT_EQ(w3.no_frame, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_FALSE(w3.seen.empty());
  for (const ViewCoverage& c : d.coverage)
    if (c.camera_id != "w3") {
      EXPECT_TRUE(c.no_frame.empty()) << c.camera_id;
    }
  EXPECT_NE(report.missing.find("1 of 7 cameras sent no frame for some of the 40 views (w3 10)"), std::string::npos)
      << report.missing;
  bool noted = false;
  for (const std::string& n : report.notes) noted = noted || n.find("camera 'w3': no frame for 10 of 40 views (0–9)") == 0;
  EXPECT_TRUE(noted);
  for (const PatternObservation& o : d.observations)
    if (d.cameras[o.camera].id == "w3") {
      EXPECT_GE(o.view, 10);
    }
  ASSERT_TRUE(d.world_reference.has_value());  // the other cameras saw the floor view
  EXPECT_EQ(FindDataProblem(d), "");
}

TEST_F(MissingViewsTest, AUnitThatNeverStreamedIsLeftOutAndNamedNotAFailure) {
  Rewrite([](const std::string& unit, int) { return unit == "edge-w3"; });
  SessionInputReport report;
  const CalibrationData d = Read(&report);
  EXPECT_EQ(d.NumCameras(), 6);
  ASSERT_EQ(d.left_out.size(), 1u);
  EXPECT_EQ(d.left_out[0].camera_id, "w3");
  EXPECT_EQ(d.left_out[0].why, "its unit sent no frame in the calibration phase (not connected)");
  for (const CameraToCalibrate& c : d.cameras) EXPECT_NE(c.id, "w3");
  EXPECT_EQ(FindDataProblem(d), "");  // observations re-indexed onto the cameras kept
}

TEST_F(MissingViewsTest, TheFloorViewPlacesTheWorldWithTheCamerasThatSawIt) {
  Rewrite([](const std::string& unit, int view) { return view == 0 && (unit == "edge-w0" || unit == "edge-w1"); });
  SessionInputReport report;
  const CalibrationData d = Read(&report);
  ASSERT_TRUE(d.world_reference.has_value());
  EXPECT_EQ(d.world_reference->view, 0);
  bool noted = false;
  for (const std::string& n : report.notes)
    noted = noted || (n.find("the floor view (view 0) places the world with the cameras that saw it") == 0 &&
                      n.find("w0, w1 sent no frame for it") != std::string::npos);
  EXPECT_TRUE(noted);
}

TEST_F(MissingViewsTest, AFloorViewNoCameraSawIsOneLineNamingWhoSentNoFrame) {
  // Units w0 and w1 were away at view 0; every other unit looked and did not see the pattern.
  Rewrite([](const std::string&, int view) { return view == 0; }, /*strip_pattern=*/true);
  Rewrite([](const std::string& unit, int view) { return view == 0 && (unit == "edge-w0" || unit == "edge-w1"); });
  SessionInputReport report;
  const std::string error = testing::ErrorOf([&] { Read(&report); });
  EXPECT_EQ(error.find('\n'), std::string::npos);
  EXPECT_NE(error.find("the floor view (view 0) is seen by no camera: 5 sent a frame for it without the pattern, "
                       "and w0, w1 sent no frame (their units were not streaming then)"),
            std::string::npos)
      << error;
}

// The issue-18 case: a studio.yaml whose pattern has rows and cols swapped. Every detection of the session is
// then "another pattern"; before, the first error was "the floor view (view 0) is seen by no camera".
TEST_F(MissingViewsTest, AStudioWithRowsAndColsSwappedIsNamedAsSuch) {
  const session::SessionPaths paths(dir_);
  Studio studio = session::ReadSessionStudio(paths);
  const int rows = studio.pattern.rows, cols = studio.pattern.cols;
  ASSERT_NE(rows, cols);
  std::swap(studio.pattern.rows, studio.pattern.cols);
  SessionInputReport report;
  const std::string error = testing::ErrorOf([&] { ReadSessionObservations(paths, studio, {}, &report); });
  EXPECT_EQ(error.find('\n'), std::string::npos);
  const std::string studio_text = PatternSizeText(cols, rows) + " asymmetric circles";
  const std::string session_text = PatternSizeText(rows, cols) + " asymmetric circles";
  EXPECT_NE(error.find(paths.StudioYaml().string() + ": pattern: the studio's pattern is " + studio_text +
                       " (rows x cols), but the "),
            std::string::npos)
      << error;
  EXPECT_NE(error.find(" pattern detections of the session are "), std::string::npos) << error;
  EXPECT_NE(error.find(" " + session_text + ": are rows and cols swapped in its pattern?"), std::string::npos) << error;
  EXPECT_EQ(error.find("floor view"), std::string::npos) << error;
}

// Some detections of another board (a second board left in view): ignored, and a note says what they were.
TEST_F(MissingViewsTest, DetectionsOfAnotherBoardAreIgnoredAndNamed) {
  const session::SessionPaths paths(dir_);
  const Studio studio = session::ReadSessionStudio(paths);
  // w2's frames of views 5–9 carry a 6x9 chessboard instead.
  int view = 0;
  Edit([&](const std::string& unit, int, v1::FeatureFrame* frame) {
    if (unit != "edge-w2" || !frame->has_pattern()) return true;
    if (view >= 5 && view < 10) {
      v1::PatternDetection* p = frame->mutable_pattern();
      p->set_kind(v1::PATTERN_KIND_CHESSBOARD);
      p->set_rows(6);
      p->set_cols(9);
    }
    ++view;
    return true;
  });
  SessionInputReport report;
  ReadSessionObservations(paths, studio, {}, &report);
  const std::string expected = "5 detections ignored: 5 6x9 chessboard, not the studio's " +
                               PatternSizeText(studio.pattern.rows, studio.pattern.cols) +
                               " asymmetric circles (rows x cols)";
  bool found = false;
  for (const std::string& n : report.notes) found = found || n == expected;
  EXPECT_TRUE(found) << "no note '" << expected << "'";
}

}  // namespace
}  // namespace lightcap::calib
