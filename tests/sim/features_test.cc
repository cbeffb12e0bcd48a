// Tests of the features level against independent references: OpenCV's projections, the blob model of
// DESIGN §2.4–2.5 recomputed here, and the statistics of the injected noise.
#include "sim/features.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <vector>

#include "common/session/probe_files.h"
#include "common/session/session_log.h"
#include "common/session/truth.h"
#include "sim/session_writer.h"
#include "sim/studio_generator.h"
#include "tests/sim/sim_test_support.h"

namespace lightcap::sim {
namespace {

// Noise-free projections agree with OpenCV to rounding: ~1e-13 px for ~1000 px coordinates; 1e-9 px leaves
// four orders of margin and still catches any modelling difference (a wrong sign of p1 moves pixels by > 1e-3).
constexpr double kProjectionTolerancePx = 1e-9;
// The blob model recomputed with acos instead of atan2 agrees to a few ε relative (see BlobBrightness below).
constexpr double kBrightnessRelTolerance = 1e-12;

cv::Mat CameraMatrix(const CameraIntrinsics& c) {
  return (cv::Mat_<double>(3, 3) << c.params[0], 0, c.params[2], 0, c.params[1], c.params[3], 0, 0, 1);
}

cv::Mat Distortion(const CameraIntrinsics& c) {
  return cv::Mat(std::vector<double>(c.params.begin() + 4, c.params.end()), true).reshape(1, 1);
}

void RvecTvec(const Rigid3d& T_cam_x, cv::Mat* rvec, cv::Mat* tvec) {
  const Eigen::Matrix3d R = T_cam_x.rotation.toRotationMatrix();
  cv::Mat Rcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) Rcv.at<double>(r, c) = R(r, c);
  }
  cv::Rodrigues(Rcv, *rvec);
  *tvec = (cv::Mat_<double>(3, 1) << T_cam_x.translation.x(), T_cam_x.translation.y(), T_cam_x.translation.z());
}

// A noise-free default session written to disk, with its truth and blobs read back (so the formats are tested).
class NoiseFreeSession : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(testing::WriteNoiseFreeDefaultSession("lightcap-test-sim-noise-free-"));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static session::SessionPaths Paths() { return session::SessionPaths(*dir_); }
  static std::filesystem::path* dir_;
};
std::filesystem::path* NoiseFreeSession::dir_ = nullptr;

TEST_F(NoiseFreeSession, PatternPointsEqualOpenCvProjectPoints) {
  const session::Truth truth = session::ReadTruth(Paths().TruthYaml());
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : truth.pattern.ObjectPoints()) object.emplace_back(p.x(), p.y(), p.z());
  std::map<std::string, std::string> camera_of_unit;
  std::map<std::string, int> detections;
  session::SessionLogReader reader(Paths());
  v1::SessionRecord record;
  bool hand_eye = false;  // the standing pattern of the hand-eye phase: tests/sim/handeye_test.cc
  while (reader.Next(&record)) {
    if (record.has_phase() && record.phase().phase() == v1::PHASE_HAND_EYE) hand_eye = record.phase().begin();
    if (!record.has_envelope() || hand_eye) continue;
    const v1::Envelope& e = record.envelope();
    if (e.has_hello()) camera_of_unit[e.header().unit_id()] = e.hello().camera_id();
    if (!e.has_features() || !e.features().has_pattern()) continue;
    const session::TruthCamera* cam = truth.FindCamera(camera_of_unit.at(e.header().unit_id()));
    ASSERT_NE(cam, nullptr);
    const session::TruthView* view = nullptr;
    for (const session::TruthView& v : truth.views) {
      if (v.timestamp_ns == e.header().capture_timestamp_ns() - cam->clock_offset_ns) view = &v;
    }
    ASSERT_NE(view, nullptr) << "no view at " << e.header().capture_timestamp_ns();
    cv::Mat rvec, tvec;
    RvecTvec(cam->T_world_cam->Inverse() * view->T_world_pattern, &rvec, &tvec);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(object, rvec, tvec, CameraMatrix(cam->intrinsics), Distortion(cam->intrinsics), expected);
    const auto& xy = e.features().pattern().xy();
    ASSERT_EQ(xy.size(), 2 * static_cast<int>(expected.size()));
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_NEAR(xy[2 * static_cast<int>(i)], expected[i].x, kProjectionTolerancePx)
          << cam->id << " view " << view->index;
      EXPECT_NEAR(xy[2 * static_cast<int>(i) + 1], expected[i].y, kProjectionTolerancePx) << cam->id;
    }
    ++detections[cam->id];
  }
  EXPECT_EQ(detections.size(), 7u);  // 6 witnesses and the principal (pseudo-unit "principal")
  EXPECT_GT(detections["principal"], 5);
}

// The silhouette of a sphere (camera frame centre c, radius r) through OpenCV: the tangent cone's boundary circle
// (centre c·(1 − r²/|c|²), radius r·√(1 − r²/|c|²), normal c) sampled at `n` points, cv::projectPoints, and the
// polygon's shoelace area centroid — independent of lightcap's ProjectSphere (common/camera/sphere_image.h).
cv::Point2d OpenCvSilhouetteCentroid(const Eigen::Vector3d& c, double r, const CameraIntrinsics& k, int n) {
  const double q = 1.0 - r * r / c.squaredNorm();
  const Eigen::Vector3d centre = c * q, axis = c.normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  std::vector<cv::Point3d> rim;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    const Eigen::Vector3d p = centre + r * std::sqrt(q) * (std::cos(t) * u + std::sin(t) * v);
    rim.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<cv::Point2d> image;
  cv::projectPoints(rim, cv::Mat::zeros(3, 1, CV_64F), cv::Mat::zeros(3, 1, CV_64F), CameraMatrix(k), Distortion(k),
                    image);
  double area = 0, cx = 0, cy = 0;
  for (int i = 0; i < n; ++i) {
    const cv::Point2d& a = image[i];
    const cv::Point2d& b = image[(i + 1) % n];
    const double w = a.x * b.y - b.x * a.y;
    area += w, cx += (a.x + b.x) * w, cy += (a.y + b.y) * w;
  }
  return {cx / (3.0 * area), cy / (3.0 * area)};
}

// A still rig's marker detections are its spheres' silhouette centroids (what a detector measures; sim/observation.h)
// as OpenCV computes them at 2048 outline points. Tolerance 2e-5 of the marker's radius: the simulator's 128-point
// polygon is off the curve's centroid by O(1/n²) of the radius (sphere_image.h; measured here at most 5e-6 of it,
// 1.0e-4 px for the largest, 25 px radius markers near the distorted image edges). The centroids
// lie measurably off the centres' projections (more than 0.01 px somewhere), so a centre passed for a centroid fails.
TEST_F(NoiseFreeSession, MarkersOfStillFramesEqualOpenCvSilhouetteCentroids) {
  const session::Truth truth = session::ReadTruth(Paths().TruthYaml());
  const Studio studio = session::ReadSessionStudio(Paths());
  std::map<std::string, std::string> camera_of_unit;
  session::SessionLogReader reader(Paths());
  v1::SessionRecord record;
  int checked = 0;
  double largest_offset = 0, worst_ratio = 0;
  while (reader.Next(&record)) {
    if (!record.has_envelope()) continue;
    const v1::Envelope& e = record.envelope();
    if (e.has_hello()) camera_of_unit[e.header().unit_id()] = e.hello().camera_id();
    if (!e.has_features() || e.features().markers_size() == 0) continue;
    const session::TruthCamera* cam = truth.FindCamera(camera_of_unit.at(e.header().unit_id()));
    const int64_t t = e.header().capture_timestamp_ns() - cam->clock_offset_ns;
    const session::TruthProbe* still = nullptr;
    for (const session::TruthProbe& p : truth.probes) {
      if (t >= p.window_begin_ns && t <= p.window_end_ns) still = &p;
    }
    if (still == nullptr) continue;  // the rig moves: checked by RigPoseAt's test
    std::vector<cv::Point2d> expected, centres;
    std::vector<cv::Point3d> markers;
    for (const RigMarker& m : studio.rig->markers) {
      const Eigen::Vector3d c = cam->T_world_cam->Inverse() * (still->T_world_rig * m.position_rig_m);
      expected.push_back(OpenCvSilhouetteCentroid(c, 0.5 * m.diameter_m, cam->intrinsics, 2048));
      markers.emplace_back(c.x(), c.y(), c.z());
    }
    cv::projectPoints(markers, cv::Mat::zeros(3, 1, CV_64F), cv::Mat::zeros(3, 1, CV_64F),
                      CameraMatrix(cam->intrinsics), Distortion(cam->intrinsics), centres);
    for (const v1::MarkerDetection& d : e.features().markers()) {
      double best = 1e300;
      std::size_t which = 0;
      for (std::size_t i = 0; i < expected.size(); ++i) {
        if (studio.rig->markers[i].color_class != d.color_class()) continue;
        const double dist = std::hypot(d.x() - expected[i].x, d.y() - expected[i].y);
        if (dist < best) best = dist, which = i;
      }
      const double radius_px = std::sqrt(d.area_px() / M_PI);
      worst_ratio = std::max(worst_ratio, best / radius_px);
      EXPECT_LE(best, 2e-5 * radius_px) << cam->id << " " << d.color_class() << " radius " << radius_px;
      largest_offset = std::max(largest_offset, std::hypot(expected[which].x - centres[which].x,
                                                           expected[which].y - centres[which].y));
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(largest_offset, 0.01);
  std::printf("worst discrepancy / radius %.3g, largest centroid offset %.3f px\n", worst_ratio, largest_offset);
}

TEST_F(NoiseFreeSession, BlobCentroidsEqualOpenCvFisheyeProjectPoints) {
  const session::Truth truth = session::ReadTruth(Paths().TruthYaml());
  const session::ProbeBlobs blobs = session::ReadProbeBlobs(Paths().BlobsYaml());
  const session::TruthCamera* probe = truth.FindCamera(blobs.camera_id);
  ASSERT_NE(probe, nullptr);
  int checked = 0;
  for (const session::TruthProbe& p : truth.probes) {
    const session::ProbeBlobList& list = blobs.probes[static_cast<std::size_t>(p.index)];
    ASSERT_EQ(list.blobs.size(), p.blob_lamps.size());
    for (std::size_t j = 0; j < list.blobs.size(); ++j) {
      const Eigen::Vector3d L = truth.FindLamp(p.blob_lamps[j])->position_m;
      if (!((p.T_world_probe.Inverse() * L).z() > 0.0)) continue;  // OpenCV's fisheye model stops at 90°
      cv::Mat rvec, tvec;
      RvecTvec(p.T_world_probe.Inverse(), &rvec, &tvec);
      std::vector<cv::Point2d> expected;
      cv::fisheye::projectPoints(std::vector<cv::Point3d>{{L.x(), L.y(), L.z()}}, expected, rvec, tvec,
                                 CameraMatrix(probe->intrinsics), Distortion(probe->intrinsics));
      EXPECT_NEAR(list.blobs[j].centroid_px.x(), expected[0].x, kProjectionTolerancePx);
      EXPECT_NEAR(list.blobs[j].centroid_px.y(), expected[0].y, kProjectionTolerancePx);
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

// B = I(φ)·C(θ)/‖P − L‖², recomputed from the truth file with acos (the simulator uses atan2): both are within a
// few ε of the true angle wherever it matters (acos loses accuracy only near 0 and π, where φ² and θ² are tiny
// against k2 and 1), so B agrees to ~1e-15 relative; 1e-12 is the bound.
TEST_F(NoiseFreeSession, BlobBrightnessEqualsTheModel) {
  const session::Truth truth = session::ReadTruth(Paths().TruthYaml());
  const session::ProbeBlobs blobs = session::ReadProbeBlobs(Paths().BlobsYaml());
  const double alpha = truth.radiometric_alpha;
  const double max_theta = 95.0 * std::numbers::pi / 180.0;  // default.yaml: 190° field of view
  int checked = 0, unseen = 0;
  for (const session::TruthProbe& p : truth.probes) {
    const Eigen::Vector3d P = p.T_world_probe.translation;
    const Eigen::Vector3d axis = p.T_world_probe.rotation * Eigen::Vector3d::UnitZ();
    for (const session::TruthLamp& lamp : truth.lamps) {
      const Eigen::Vector3d v = P - lamp.position_m;
      const double phi = std::acos(std::clamp(lamp.direction.dot(v) / v.norm(), -1.0, 1.0));
      const double theta = std::acos(std::clamp(axis.dot(-v) / v.norm(), -1.0, 1.0));
      const double intensity = lamp.k1 * phi * phi + lamp.k2;
      const double expected = intensity * (alpha * theta * theta + 1.0) / v.squaredNorm();
      const auto it = std::find(p.blob_lamps.begin(), p.blob_lamps.end(), lamp.id);
      if (it == p.blob_lamps.end()) {
        // Not seen: outside the beam, outside the lens's image circle, or projecting off the sensor.
        ++unseen;
        if (intensity > 0.0 && theta < max_theta - 1e-9) {
          std::vector<cv::Point2d> uv;
          ASSERT_GT(axis.dot(-v), 0.0) << "a lamp below the horizon must be out of the beam or the circle";
          cv::Mat rvec, tvec;
          RvecTvec(p.T_world_probe.Inverse(), &rvec, &tvec);
          const session::TruthCamera* probe = truth.FindCamera(blobs.camera_id);
          cv::fisheye::projectPoints(
              std::vector<cv::Point3d>{{lamp.position_m.x(), lamp.position_m.y(), lamp.position_m.z()}}, uv, rvec, tvec,
              CameraMatrix(probe->intrinsics), Distortion(probe->intrinsics));
          EXPECT_TRUE(uv[0].x < -0.5 || uv[0].y < -0.5 || uv[0].x > probe->intrinsics.width - 0.5 ||
                      uv[0].y > probe->intrinsics.height - 0.5)
              << "lamp " << lamp.id << " probe " << p.index;
        }
        continue;
      }
      const double measured = blobs.probes[static_cast<std::size_t>(p.index)]
                                  .blobs[static_cast<std::size_t>(it - p.blob_lamps.begin())]
                                  .brightness_sum;
      EXPECT_NEAR(measured, expected, kBrightnessRelTolerance * expected) << lamp.id << " probe " << p.index;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(unseen, 0);  // default.yaml has probes outside some beams
}

struct Samples {
  double sum = 0, sum_sq = 0;
  int n = 0;
  void Add(double d) {
    sum += d;
    sum_sq += d * d;
    ++n;
  }
};

// For n independent N(0, σ²) draws the mean has σ/√n and the mean square Σd²/n has σ²·√(2/n) standard error;
// 5 standard errors fail by chance with probability < 6e-7 each.
void ExpectNormal(const Samples& s, double sigma, const std::string& what) {
  ASSERT_GT(s.n, 50) << what;
  const double n = s.n;
  EXPECT_LE(std::abs(s.sum / n), 5.0 * sigma / std::sqrt(n)) << what << " mean, n = " << s.n;
  EXPECT_LE(std::abs(s.sum_sq / n / (sigma * sigma) - 1.0), 5.0 * std::sqrt(2.0 / n))
      << what << " variance, n = " << s.n;
}

TEST(FeatureNoise, StatisticsMatchTheConfiguredSigma) {
  Scenario clean = LoadScenario(testing::DefaultScenarioPath());
  testing::SwitchOffNoise(&clean);
  Scenario noisy = clean;
  noisy.noise.pattern_px = 0.5;
  noisy.noise.marker_px = 0.7;
  noisy.noise.blob_centroid_px = 0.3;
  noisy.noise.blob_brightness_rel = 0.05;
  const GeneratedStudio g = GenerateStudio(clean);
  const SimulatedFeatures a = SimulateFeatures(clean, g, session::SimulationLevel::kFeatures);
  const SimulatedFeatures b = SimulateFeatures(noisy, g, session::SimulationLevel::kFeatures);
  ASSERT_EQ(a.records.size(), b.records.size());
  Samples pattern, marker, centroid, brightness;
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    if (!a.records[i].has_envelope() || !a.records[i].envelope().has_features()) continue;
    const v1::FeatureFrame& fa = a.records[i].envelope().features();
    const v1::FeatureFrame& fb = b.records[i].envelope().features();
    ASSERT_EQ(fa.has_pattern(), fb.has_pattern());
    for (int k = 0; k < fa.pattern().xy_size(); ++k) pattern.Add(fb.pattern().xy(k) - fa.pattern().xy(k));
    // Markers come in raster order of the noisy centroids; pair each with the nearest clean one.
    ASSERT_EQ(fa.markers_size(), fb.markers_size());
    for (const v1::MarkerDetection& mb : fb.markers()) {
      const v1::MarkerDetection* nearest = nullptr;
      for (const v1::MarkerDetection& ma : fa.markers()) {
        if (ma.color_class() == mb.color_class() &&
            (nearest == nullptr ||
             std::hypot(ma.x() - mb.x(), ma.y() - mb.y()) < std::hypot(nearest->x() - mb.x(), nearest->y() - mb.y()))) {
          nearest = &ma;
        }
      }
      marker.Add(mb.x() - nearest->x());
      marker.Add(mb.y() - nearest->y());
    }
  }
  for (std::size_t p = 0; p < a.blobs.probes.size(); ++p) {
    ASSERT_EQ(a.blob_lamps[p].size(), b.blob_lamps[p].size());
    for (std::size_t j = 0; j < b.blob_lamps[p].size(); ++j) {
      const std::size_t k = static_cast<std::size_t>(
          std::find(a.blob_lamps[p].begin(), a.blob_lamps[p].end(), b.blob_lamps[p][j]) - a.blob_lamps[p].begin());
      const session::ProbeBlob& clean_blob = a.blobs.probes[p].blobs[k];
      const session::ProbeBlob& noisy_blob = b.blobs.probes[p].blobs[j];
      centroid.Add(noisy_blob.centroid_px.x() - clean_blob.centroid_px.x());
      centroid.Add(noisy_blob.centroid_px.y() - clean_blob.centroid_px.y());
      brightness.Add(noisy_blob.brightness_sum / clean_blob.brightness_sum - 1.0);
    }
  }
  ExpectNormal(pattern, 0.5, "pattern_px");
  ExpectNormal(marker, 0.7, "marker_px");
  ExpectNormal(centroid, 0.3, "blob_centroid_px");
  ExpectNormal(brightness, 0.05, "blob_brightness_rel");
}

TEST(RigPose, StillInsideWindowsMovingBetween) {
  const GeneratedStudio g = GenerateStudio(testing::SmallScenario());
  const session::Truth& truth = g.truth;
  ASSERT_GE(truth.probes.size(), 2u);
  for (std::size_t i = 0; i < truth.probes.size(); ++i) {
    const session::TruthProbe& p = truth.probes[i];
    bool moving = true;
    for (const int64_t t : {p.window_begin_ns, p.capture_timestamp_ns, p.window_end_ns}) {
      const Rigid3d T = RigPoseAt(truth, t, &moving);
      EXPECT_FALSE(moving);
      EXPECT_EQ(T.translation, p.T_world_rig.translation);
    }
    if (i + 1 == truth.probes.size()) continue;
    const session::TruthProbe& q = truth.probes[i + 1];
    const Rigid3d mid = RigPoseAt(truth, (p.window_end_ns + q.window_begin_ns) / 2, &moving);
    EXPECT_TRUE(moving);
    // Smoothstep at the middle of the transit is exactly half way.
    EXPECT_NEAR((mid.translation - 0.5 * (p.T_world_rig.translation + q.T_world_rig.translation)).norm(), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace lightcap::sim
