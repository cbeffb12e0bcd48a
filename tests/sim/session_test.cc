// Tests of simulated session folders: determinism, the log's sequence/time rules, coverage of the default
// studio, the session's studio.yaml, and the images level.
#include "sim/session_writer.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "common/io/text_file.h"
#include "common/session/probe_files.h"
#include "common/session/session_log.h"
#include "common/session/truth.h"
#include "common/wire/envelope.h"
#include "sim/features.h"
#include "sim/observation.h"
#include "sim/render/hdr_io.h"
#include "sim/studio_generator.h"
#include "tests/sim/sim_test_support.h"

namespace lightcap::sim {
namespace {

std::map<std::string, std::string> ReadFolder(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[std::filesystem::relative(e.path(), root).generic_string()] = ReadTextFile(e.path());
  }
  return files;
}

SimulationSummary Write(const Scenario& s, const std::filesystem::path& dir,
                        session::SimulationLevel level = session::SimulationLevel::kFeatures) {
  SimulationOptions options;
  options.level = level;
  return WriteSession(s, options, dir);
}

void ExpectSamePose(const Rigid3d& a, const Rigid3d& b, const std::string& what) {
  EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs()) << what;
  EXPECT_EQ(a.translation, b.translation) << what;
}

TEST(SimulatedSession, SameSeedGivesByteIdenticalFolders) {
  const Scenario s = LoadScenario(testing::DefaultScenarioPath());
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const SimulationSummary summary = Write(s, dir / "a");
  Write(s, dir / "b");
  const auto a = ReadFolder(dir / "a");
  const auto b = ReadFolder(dir / "b");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs";
  }
  std::vector<std::string> names;
  for (const auto& [name, bytes] : a) names.push_back(name);
  EXPECT_EQ(names, summary.files);
  EXPECT_EQ(names, (std::vector<std::string>{"handeye/captures.yaml", "handeye/pattern_points.yaml",
                                             "log/features.lclog", "probes/blobs.yaml", "probes/captures.yaml",
                                             "session.yaml", "studio.yaml", "truth/truth.yaml"}));
  EXPECT_TRUE(std::filesystem::is_directory(dir / "a" / "out"));
  EXPECT_TRUE(summary.warnings.empty());
}

TEST(SimulatedSession, DifferentSeedChangesNoiseNotGeometry) {
  Scenario s = LoadScenario(testing::DefaultScenarioPath());
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  Write(s, dir / "a");
  s.seed = 2;
  Write(s, dir / "b");
  const auto a = ReadFolder(dir / "a");
  const auto b = ReadFolder(dir / "b");
  EXPECT_NE(a.at("log/features.lclog"), b.at("log/features.lclog"));
  EXPECT_NE(a.at("probes/blobs.yaml"), b.at("probes/blobs.yaml"));
  EXPECT_EQ(a.at("probes/captures.yaml"), b.at("probes/captures.yaml"));
  const session::Truth ta = session::ReadTruth(dir / "a" / "truth" / "truth.yaml");
  const session::Truth tb = session::ReadTruth(dir / "b" / "truth" / "truth.yaml");
  EXPECT_EQ(tb.seed, 2u);
  ASSERT_EQ(ta.cameras.size(), tb.cameras.size());
  bool offsets_differ = false;
  for (std::size_t i = 0; i < ta.cameras.size(); ++i) {
    EXPECT_EQ(ta.cameras[i].intrinsics.params, tb.cameras[i].intrinsics.params);
    if (ta.cameras[i].T_world_cam)
      ExpectSamePose(*ta.cameras[i].T_world_cam, *tb.cameras[i].T_world_cam, ta.cameras[i].id);
    offsets_differ = offsets_differ || ta.cameras[i].clock_offset_ns != tb.cameras[i].clock_offset_ns;
  }
  EXPECT_TRUE(offsets_differ);  // clock offsets are noise
  ASSERT_EQ(ta.views.size(), tb.views.size());
  for (std::size_t i = 0; i < ta.views.size(); ++i) {
    ExpectSamePose(ta.views[i].T_world_pattern, tb.views[i].T_world_pattern, "view");
    EXPECT_EQ(ta.views[i].seen_by, tb.views[i].seen_by);
  }
  ASSERT_EQ(ta.probes.size(), tb.probes.size());
  for (std::size_t i = 0; i < ta.probes.size(); ++i)
    ExpectSamePose(ta.probes[i].T_world_probe, tb.probes[i].T_world_probe, "probe");
}

TEST(SimulatedSession, LogReadsBackWithGaplessSequencesAndIncreasingTimes) {
  const Scenario s = LoadScenario(testing::DefaultScenarioPath());
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const SimulationSummary summary = Write(s, dir);
  session::SessionLogReader reader{session::SessionPaths(dir)};
  struct Unit {
    uint64_t last_sequence = 0;
    int64_t last_capture_ns = 0;
    uint64_t boot_id = 0;
  };
  std::map<std::string, Unit> units;
  std::vector<std::pair<v1::Phase, bool>> phases;
  std::vector<int64_t> captures;
  int64_t last_host_ns = 0;
  uint64_t records = 0;
  v1::SessionRecord record;
  while (reader.Next(&record)) {
    ++records;
    EXPECT_GE(record.host_timestamp_ns(), last_host_ns);
    last_host_ns = record.host_timestamp_ns();
    if (record.has_phase()) phases.emplace_back(record.phase().phase(), record.phase().begin());
    if (record.has_probe_capture() && record.probe_capture().purpose() == v1::CAPTURE_LIGHTS) {
      EXPECT_EQ(record.probe_capture().probe_index(), captures.size());
      captures.push_back(record.probe_capture().capture_timestamp_ns());
    }
    if (!record.has_envelope()) continue;
    std::string why;
    ASSERT_EQ(wire::ValidateEnvelope(record.envelope(), &why), wire::DecodeStatus::kOk) << why;
    const v1::Header& h = record.envelope().header();
    Unit& u = units[h.unit_id()];
    if (u.last_sequence == 0) {
      EXPECT_TRUE(record.envelope().has_hello()) << h.unit_id() << ": the first message is the hello";
      u.boot_id = h.boot_id();
    }
    EXPECT_EQ(h.sequence(), u.last_sequence + 1) << h.unit_id();
    EXPECT_GT(h.capture_timestamp_ns(), u.last_capture_ns) << h.unit_id() << " #" << h.sequence();
    EXPECT_EQ(h.boot_id(), u.boot_id);
    u.last_sequence = h.sequence();
    u.last_capture_ns = h.capture_timestamp_ns();
  }
  EXPECT_EQ(records, summary.records);
  EXPECT_EQ(reader.corrupt_records() + reader.undecodable(), 0u);
  EXPECT_EQ(units.size(), 7u);  // 6 witness units and the principal pseudo-unit
  EXPECT_TRUE(units.count("principal"));
  EXPECT_EQ(phases, (std::vector<std::pair<v1::Phase, bool>>{{v1::PHASE_CALIBRATION, true},
                                                             {v1::PHASE_CALIBRATION, false},
                                                             {v1::PHASE_PROBING, true},
                                                             {v1::PHASE_PROBING, false},
                                                             {v1::PHASE_HAND_EYE, true},
                                                             {v1::PHASE_HAND_EYE, false}}));
  const session::ProbeCaptures index = session::ReadProbeCaptures(dir / "probes" / "captures.yaml");
  ASSERT_EQ(index.captures.size(), captures.size());
  for (std::size_t i = 0; i < captures.size(); ++i) EXPECT_EQ(index.captures[i].capture_timestamp_ns, captures[i]);
  EXPECT_GT(summary.moving_frames, 0u);  // frames while the rig moves are in the log
}

TEST(SimulatedSession, MessageLossLeavesSequenceGaps) {
  Scenario s = testing::SmallScenario();
  s.noise.message_loss = 0.2;
  const GeneratedStudio g = GenerateStudio(s);
  const SimulatedFeatures f = SimulateFeatures(s, g, session::SimulationLevel::kFeatures);
  std::map<std::string, uint64_t> last;
  uint64_t gaps = 0;
  for (const v1::SessionRecord& r : f.records) {
    if (!r.has_envelope()) continue;
    const v1::Header& h = r.envelope().header();
    gaps += h.sequence() - last[h.unit_id()] - 1;
    last[h.unit_id()] = h.sequence();
  }
  EXPECT_GT(f.lost_messages, 0u);
  EXPECT_GT(gaps, 0u);
  EXPECT_LE(gaps, f.lost_messages);  // losses after a unit's last delivered message leave no gap
}

TEST(DefaultScenario, IsWellConditioned) {
  const Scenario s = LoadScenario(testing::DefaultScenarioPath());
  const GeneratedStudio g = GenerateStudio(s);
  EXPECT_TRUE(g.warnings.empty()) << g.warnings.front();
  const session::Truth& truth = g.truth;
  ASSERT_FALSE(truth.views.empty());
  EXPECT_TRUE(truth.views[0].floor);
  EXPECT_EQ(truth.views[0].T_world_pattern.translation, Eigen::Vector3d::Zero());
  for (const session::TruthCamera& cam : truth.cameras) {
    if (cam.role == CameraRole::kProbe) continue;
    int seen = 0;
    for (const session::TruthView& v : truth.views) seen += std::count(v.seen_by.begin(), v.seen_by.end(), cam.id);
    EXPECT_GE(seen, 10) << cam.id;
    EXPECT_EQ(std::count(truth.views[0].seen_by.begin(), truth.views[0].seen_by.end(), cam.id), 1)
        << cam.id << " floor";
  }
  for (const session::TruthProbe& p : truth.probes) EXPECT_GE(p.rig_seen_by.size(), 2u) << "probe " << p.index;
  for (const session::TruthLamp& lamp : truth.lamps) {
    int seen = 0;
    for (const session::TruthProbe& p : truth.probes)
      seen += std::count(p.lamps_seen.begin(), p.lamps_seen.end(), lamp.id);
    EXPECT_GE(seen, 2) << lamp.id;
  }
}

TEST(DefaultScenario, GeneratorReportsWhatIsNotSeen) {
  Scenario s = testing::SmallScenario();
  s.lamps[1].direction = Eigen::Vector3d(0, 0, 1);  // the fill lamp points at the ceiling
  s.calibration.min_views_per_camera = 1000;
  const GeneratedStudio g = GenerateStudio(s);
  EXPECT_NE(std::find(g.warnings.begin(), g.warnings.end(),
                      "lamp fill is seen by 0 probes: it cannot be triangulated (needs ≥ 2)"),
            g.warnings.end());
  int few_views = 0;
  for (const std::string& w : g.warnings)
    few_views += w.find("fewer than calibration.min_views_per_camera = 1000") != std::string::npos;
  EXPECT_EQ(few_views, 4);
}

TEST(SimulatedSession, StudioYamlHoldsWhatTheHostKnowsBeforeCalibration) {
  Scenario s = testing::SmallScenario();
  s.noise.T_rig_cam_rotation_rad = 0.01;
  s.noise.T_rig_cam_translation_m = 0.002;
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  Write(s, dir);
  const Studio studio = session::ReadSessionStudio(session::SessionPaths(dir));
  const session::Truth truth = session::ReadTruth(dir / "truth" / "truth.yaml");
  ASSERT_EQ(studio.cameras.size(), 5u);
  for (const StudioCamera& cam : studio.cameras) {
    EXPECT_FALSE(cam.T_world_cam.has_value()) << cam.id;
    EXPECT_EQ(cam.HasIntrinsicParams(), cam.role == CameraRole::kProbe) << cam.id;
    EXPECT_EQ(cam.unit_id.empty(), cam.role != CameraRole::kWitness) << cam.id;
  }
  ASSERT_TRUE(studio.rig && studio.rig->T_rig_cam && studio.rig->T_rig_cam_sigma);
  EXPECT_EQ(*studio.radiometric_alpha, -0.05);
  // The nominal T_rig_cam is the true one with an error of the configured size (≈ 1 cm ± a few σ here).
  const Eigen::Vector3d t_nominal = studio.rig->T_rig_cam->translation;
  EXPECT_GT((t_nominal - truth.T_rig_cam.translation).norm(), 0.0);
  EXPECT_LT((t_nominal - truth.T_rig_cam.translation).norm(), 5 * 0.002 * std::sqrt(3.0));
}

TEST(SimulatedSession, ImagesLevelWritesEveryImageDeterministically) {
  Scenario s = testing::SmallScenario();
  s.probe_exposure.exposure_times_s = {1.0 / 1000, 1.0 / 60};
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const SimulationSummary summary = Write(s, dir / "a", session::SimulationLevel::kImages);
  Write(s, dir / "b", session::SimulationLevel::kImages);
  const std::set<std::string> files(summary.files.begin(), summary.files.end());
  EXPECT_TRUE(files.count("calib/images/film/view_0006.png"));
  EXPECT_TRUE(files.count("calib/images/w2/view_0000.png"));
  EXPECT_TRUE(files.count("probes/witness/w0/capture_0003.png"));
  EXPECT_TRUE(files.count("probes/probe_0003.hdr"));
  EXPECT_TRUE(files.count("probes/probe_0003_b1.png"));
  EXPECT_FALSE(files.count("probes/blobs.yaml"));  // the host detects blobs in the images
  EXPECT_EQ(summary.images, 4u * 7 + 3u * 4 + 4u * 3);
  const cv::Mat view = cv::imread((dir / "a" / "calib/images/film/view_0000.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(view.cols, 640);
  EXPECT_EQ(view.rows, 360);
  const session::ProbeCaptures captures = session::ReadProbeCaptures(dir / "a" / "probes" / "captures.yaml");
  EXPECT_EQ(captures.captures[2].hdr_file, "probes/probe_0002.hdr");
  ASSERT_EQ(captures.captures[2].brackets.size(), 2u);
  EXPECT_EQ(captures.captures[2].brackets[1].exposure_time_s, 1.0 / 60);
  // No principal detections in the log at images level: its views are the image files.
  session::SessionLogReader reader{session::SessionPaths(dir / "a")};
  v1::SessionRecord r;
  while (reader.Next(&r)) {
    if (r.has_envelope()) {
      EXPECT_NE(r.envelope().header().unit_id(), "principal");
    }
    if (r.has_probe_capture()) {
      EXPECT_EQ(r.probe_capture().image_files_size(), 2);
    }
  }
  const auto a = ReadFolder(dir / "a");
  const auto b = ReadFolder(dir / "b");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) EXPECT_TRUE(bytes == b.at(name)) << name << " differs";
}

// The images show the truth where the features say it is: the pattern's circles at the projected centres,
// the markers at their projections, the lamps' blobs with the model's brightness. (sim/render's own tests check
// the renderers to 0.02 px and 0.5 %; this checks that the simulator hands them the right poses and values.)
TEST(SimulatedSession, ImagesShowTheTruth) {
  Scenario s = testing::SmallScenario();
  testing::SwitchOffNoise(&s);
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  Write(s, dir, session::SimulationLevel::kImages);
  const session::Truth truth = session::ReadTruth(dir / "truth" / "truth.yaml");
  const session::SessionPaths paths(dir);
  const std::vector<Eigen::Vector3d> points = truth.pattern.ObjectPoints();
  int circles = 0;
  for (const session::TruthView& view : truth.views) {
    for (const std::string& id : view.seen_by) {
      const session::TruthCamera& cam = *truth.FindCamera(id);
      const cv::Mat image = cv::imread(paths.CalibImage(id, view.index).string(), cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(image.empty());
      const auto value_at = [&](const Eigen::Vector3d& p_pattern) {
        const std::optional<Eigen::Vector2d> uv =
            Project(cam.intrinsics, cam.T_world_cam->Inverse() * (view.T_world_pattern * p_pattern));
        return static_cast<int>(
            image.at<uint8_t>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x()))));
      };
      // The smallest projected radius of a circle (board seen obliquely: a thin ellipse). The rounded centre pixel
      // lies wholly inside the ellipse only when that radius exceeds the pixel's half diagonal plus the rounding
      // offset (0.71 + 0.71 px); thinner ellipses are anti-aliased grey at their centre by design.
      const auto min_radius_px = [&](const Eigen::Vector3d& c) {
        const auto uv = [&](const Eigen::Vector3d& p) {
          return *Project(cam.intrinsics, cam.T_world_cam->Inverse() * (view.T_world_pattern * p));
        };
        double r = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 16; ++k) {
          const double a = k * M_PI / 16;
          const Eigen::Vector3d d(std::cos(a), std::sin(a), 0);
          r = std::min(r, (uv(c + 0.5 * truth.pattern.circle_diameter_m * d) - uv(c)).norm());
        }
        return r;
      };
      for (int i = 0; i + 1 < truth.pattern.cols; ++i) {
        if (min_radius_px(points[static_cast<std::size_t>(i)]) < 1.5) continue;
        EXPECT_LT(value_at(points[static_cast<std::size_t>(i)]), 100) << id << " view " << view.index;  // black print
        // Half way between two circles of one row (0.2 m apart): white board.
        EXPECT_GT(value_at(0.5 * (points[static_cast<std::size_t>(i)] + points[static_cast<std::size_t>(i + 1)])), 150)
            << id << " view " << view.index;
        ++circles;
      }
    }
  }
  EXPECT_GT(circles, 20);
  const Studio studio = session::ReadSessionStudio(paths);
  int markers = 0;
  for (const session::TruthProbe& probe : truth.probes) {
    for (const std::string& id : probe.rig_seen_by) {
      const session::TruthCamera& cam = *truth.FindCamera(id);
      const cv::Mat bgr =
          cv::imread(paths.Resolve(session::SessionPaths::RelativeWitnessCapture(id, probe.index)).string());
      for (const RigMarker& m : studio.rig->markers) {
        const std::optional<MarkerObservation> obs =
            ObserveMarker(cam.intrinsics, *cam.T_world_cam, probe.T_world_rig * m.position_rig_m, m.diameter_m);
        if (!obs || obs->area_px < 10) continue;
        const cv::Vec3b px = bgr.at<cv::Vec3b>(static_cast<int>(std::lround(obs->centre_px.y())),
                                               static_cast<int>(std::lround(obs->centre_px.x())));
        const int dominant = m.color_class == "red" ? 2 : 0;  // BGR: red markers R, blue markers B dominate
        EXPECT_GT(px[dominant], px[1] + 40) << id << " " << m.id << " probe " << probe.index;
        ++markers;
      }
    }
  }
  EXPECT_GT(markers, 10);
  const session::TruthCamera* probe_camera = truth.FindCamera("probe");
  int blobs = 0;
  for (const session::TruthProbe& probe : truth.probes) {
    const cv::Mat hdr = ReadRadianceHdr(paths.Resolve(session::SessionPaths::RelativeProbeHdr(probe.index)));
    ASSERT_FALSE(hdr.empty());
    for (const session::TruthLamp& lamp : truth.lamps) {
      const std::optional<LampObservation> obs = ObserveLamp(probe_camera->intrinsics, probe.T_world_probe, lamp,
                                                             truth.radiometric_alpha, s.probe_max_field_angle_rad);
      if (!obs) continue;
      const int r = static_cast<int>(2.0 * std::sqrt(obs->area_px / 3.14159) + 4.0);
      const cv::Rect window = cv::Rect(static_cast<int>(obs->centre_px.x()) - r,
                                       static_cast<int>(obs->centre_px.y()) - r, 2 * r + 1, 2 * r + 1) &
                              cv::Rect(0, 0, hdr.cols, hdr.rows);
      const double sum = cv::sum(hdr(window))[1];
      // Radiance RGBE stores each pixel to ≤ 0.39 % (sim/render/hdr_io.h); a footprint cut by the sensor edge
      // would lose more, so only blobs well inside are compared.
      if (window.width < 2 * r + 1 || window.height < 2 * r + 1) continue;
      EXPECT_NEAR(sum, obs->brightness, 0.005 * obs->brightness) << lamp.id << " probe " << probe.index;
      ++blobs;
    }
  }
  EXPECT_GT(blobs, 3);
}

}  // namespace
}  // namespace lightcap::sim
