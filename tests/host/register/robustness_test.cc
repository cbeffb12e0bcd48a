// Registration's handling of bad captures, each built by editing one simulated session's observations in memory:
// an occluded marker, a missing witness, a ghost blob, a moving rig, the rig seen by one camera, a wrong rig.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "host/register/rig_registration.h"
#include "tests/host/register/sim_session.h"

namespace lightcap::reg {
namespace {

using testing::MakeSimSession;
using testing::PoseError;
using testing::SimSession;

// χ²(6) 99.99 % point: a pose error inside its own covariance (per probe; 30 probes per test).
constexpr double kChi2_6 = 27.86;

SimSession& Session() {
  static SimSession* s = new SimSession(MakeSimSession(1, 0.3, "robust"));
  return *s;
}

class Cleanup : public ::testing::Environment {
 public:
  void TearDown() override { std::filesystem::remove_all(Session().dir); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new Cleanup);

std::vector<MarkerObservation> WindowOf(const SimSession& s, int probe, double window_s = 0.5) {
  return s.log.Window(s.captures.captures[probe].capture_timestamp_ns, window_s);
}

int MarkerIndex(const Rig& rig, const std::string& id) {
  for (std::size_t m = 0; m < rig.markers.size(); ++m)
    if (rig.markers[m].id == id) return static_cast<int>(m);
  return -1;
}

// The observations of marker `id` (by the true projection: within 3 px, i.e. 10σ of the 0.3 px noise, while other
// markers of its colour are ≥ 20 px away) removed.
std::vector<MarkerObservation> WithoutMarker(const SimSession& s, int probe, const std::string& id) {
  const RigMarker& m = s.studio.rig->markers[MarkerIndex(*s.studio.rig, id)];
  const Eigen::Vector3d p_world = s.truth.probes[probe].T_world_rig * m.position_rig_m;
  std::vector<MarkerObservation> out;
  for (const MarkerObservation& o : WindowOf(s, probe)) {
    const WitnessCamera& c = s.true_cams[o.camera];
    const auto uv = Project(c.intrinsics, c.T_world_cam.Inverse() * p_world);
    if (o.color_class == m.color_class && uv && (*uv - o.uv_px).norm() < 3.0) continue;
    out.push_back(o);
  }
  return out;
}

void ExpectWithinCovariance(const RigPoseEstimate& e, const SimSession& s, int probe) {
  ASSERT_TRUE(e.ok) << "probe " << probe << ": " << e.problem;
  const Eigen::Matrix<double, 6, 1> err = PoseError(e.T_world_rig, s.truth.probes[probe].T_world_rig);
  EXPECT_LT(err.dot(e.covariance.ldlt().solve(err)), kChi2_6) << "probe " << probe;
}

TEST(RegistrationRobustness, MarkerOccludedInEveryCameraRegistersFromTheOtherFour) {
  const SimSession& s = Session();
  for (const std::string id : {"y0", "r1"}) {  // a unique colour, and one of the two reds (identity by geometry)
    for (std::size_t k = 0; k < s.captures.captures.size(); ++k) {
      const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, WithoutMarker(s, k, id), {});
      ExpectWithinCovariance(e, s, k);
      if (!e.ok) continue;
      EXPECT_FALSE(e.marker_found[MarkerIndex(*s.studio.rig, id)]) << id << " probe " << k;
      EXPECT_EQ(std::count(e.marker_found.begin(), e.marker_found.end(), true), 4) << id << " probe " << k;
      EXPECT_TRUE(e.rejected.empty()) << id << " probe " << k;
    }
  }
}

TEST(RegistrationRobustness, MissingWitnessCameraTakesNoPart) {
  const SimSession& s = Session();
  for (std::size_t k = 0; k < s.captures.captures.size(); ++k) {
    std::vector<MarkerObservation> obs;
    for (const MarkerObservation& o : WindowOf(s, k))
      if (o.camera != 0) obs.push_back(o);
    const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, obs, {});
    ExpectWithinCovariance(e, s, k);
    EXPECT_EQ(std::count(e.cameras.begin(), e.cameras.end(), 0), 0) << "probe " << k;
  }
}

// A red blob in camera 1 in every frame, 300 px from every marker's projection: it is rejected as a ghost and
// listed, and the pose is the one without it (the ghost enters no candidate: bit-identical up to 1e-12).
TEST(RegistrationRobustness, SpuriousBlobOfAMarkerColourIsRejectedAndListed) {
  const SimSession& s = Session();
  int tested = 0;
  for (std::size_t k = 0; k < s.captures.captures.size(); ++k) {
    const std::vector<MarkerObservation> clean = WindowOf(s, k);
    const RigPoseEstimate reference = EstimateRigPose(*s.studio.rig, s.true_cams, clean, {});
    ASSERT_TRUE(reference.ok) << reference.problem;
    // A pixel far from every observation of camera 1 in this window.
    Eigen::Vector2d ghost(0, 0);
    double best = -1;
    for (double u = 100; u < 1900; u += 100)
      for (double v = 100; v < 1000; v += 100) {
        double d = 1e9;
        for (const MarkerObservation& o : clean)
          if (o.camera == 1) d = std::min(d, (o.uv_px - Eigen::Vector2d(u, v)).norm());
        if (d > best) {
          best = d;
          ghost = {u, v};
        }
      }
    if (best < 300) continue;
    std::vector<MarkerObservation> obs = clean;
    std::vector<uint64_t> frames;
    for (const MarkerObservation& o : clean)
      if (o.camera == 1 && std::find(frames.begin(), frames.end(), o.frame_index) == frames.end()) {
        MarkerObservation g = o;
        g.color_class = "red";
        g.uv_px = ghost;
        obs.push_back(g);
        frames.push_back(o.frame_index);
      }
    const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, obs, {});
    ASSERT_TRUE(e.ok) << "probe " << k << ": " << e.problem;
    ++tested;
    int ghosts = 0;
    for (const auto& [i, reason] : e.rejected) {
      EXPECT_GE(i, static_cast<int>(clean.size())) << "a real detection was rejected: " << reason;
      EXPECT_EQ(reason, "ghost");
      ++ghosts;
    }
    EXPECT_EQ(ghosts, static_cast<int>(frames.size())) << "probe " << k;
    EXPECT_LT(TranslationError(e.T_world_rig, reference.T_world_rig), 1e-12) << "probe " << k;
    EXPECT_LT(RotationErrorDeg(e.T_world_rig, reference.T_world_rig), 1e-9) << "probe " << k;
  }
  EXPECT_GT(tested, 20);
}

// A 2 s window around each capture takes in the rig's transits before and after the 1 s it stands still: every
// capture fails, naming the motion, and no pose comes out.
TEST(RegistrationRobustness, MovingRigFailsNamingTheMotionNeverAPose) {
  const SimSession& s = Session();
  RegistrationOptions options;
  options.window_s = 2.0;
  for (std::size_t k = 1; k + 1 < s.captures.captures.size(); ++k) {
    const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, WindowOf(s, k, options.window_s), options);
    EXPECT_FALSE(e.ok) << "probe " << k;
    EXPECT_EQ(e.problem.rfind("the rig moved ", 0), 0u) << "probe " << k << ": " << e.problem;
    EXPECT_NE(e.problem.find("during the capture window (limit 1.0 mm)"), std::string::npos) << e.problem;
    EXPECT_GT(e.motion_m, 1e-3) << "probe " << k;
    EXPECT_TRUE(e.used.empty());
    EXPECT_TRUE(e.covariance.isZero());
    EXPECT_TRUE(e.T_world_rig.translation.isZero());
  }
}

// A slow drift, 2 mm over the window (linear in time, applied to the true marker positions and re-projected with
// the true cameras plus the same noise the session has), is caught by the halves test, not only the gross motion.
TEST(RegistrationRobustness, SlowDriftAboveTheLimitFails) {
  const SimSession& s = Session();
  const int k = 10;
  std::vector<MarkerObservation> obs = WindowOf(s, k);
  const int64_t t0 = obs.front().capture_timestamp_ns, t1 = obs.back().capture_timestamp_ns;
  const Eigen::Vector3d drift(0.002, 0, 0);
  for (MarkerObservation& o : obs) {
    const double f = static_cast<double>(o.capture_timestamp_ns - t0) / static_cast<double>(t1 - t0) - 0.5;
    const WitnessCamera& c = s.true_cams[o.camera];
    // Move this detection by the image motion of the nearest marker's displacement f·drift.
    double best = 1e9;
    Eigen::Vector2d shift(0, 0);
    for (const RigMarker& m : s.studio.rig->markers) {
      const Eigen::Vector3d p = s.truth.probes[k].T_world_rig * m.position_rig_m;
      const auto a = Project(c.intrinsics, c.T_world_cam.Inverse() * p);
      const auto b = Project(c.intrinsics, c.T_world_cam.Inverse() * (p + f * drift));
      if (a && b && (*a - o.uv_px).norm() < best) {
        best = (*a - o.uv_px).norm();
        shift = *b - *a;
      }
    }
    o.uv_px += shift;
  }
  const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, obs, {});
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.problem.rfind("the rig moved ", 0), 0u) << e.problem;
  // The halves (the two frames before the middle one, the two after, at −½, −¼ and +¼, +½ of the window) have mean
  // poses 0.75 × 2 mm = 1.5 mm apart; the halves' noise is ≈ 0.2 mm, so [1, 2] mm is a ±2.5σ band.
  EXPECT_GT(e.motion_m, 1.0e-3);
  EXPECT_LT(e.motion_m, 2.0e-3);
}

TEST(RegistrationRobustness, RigSeenByOneCameraFailsNamingIt) {
  const SimSession& s = Session();
  std::vector<MarkerObservation> obs;
  for (const MarkerObservation& o : WindowOf(s, 5))
    if (o.camera == 2) obs.push_back(o);
  ASSERT_FALSE(obs.empty());
  const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, obs, {});
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.problem, "rig seen by fewer than two cameras (" + s.true_cams[2].id + ")");
  EXPECT_TRUE(e.covariance.isZero());
  const RigPoseEstimate none = EstimateRigPose(*s.studio.rig, s.true_cams, {}, {});
  EXPECT_EQ(none.problem, "rig seen by no witness camera");
}

// A rig description that does not match the markers seen (r1 10 cm off): inconsistent geometry, named.
TEST(RegistrationRobustness, WrongRigGeometryFailsNamingTheResidual) {
  const SimSession& s = Session();
  Rig rig = *s.studio.rig;
  rig.markers[MarkerIndex(rig, "r1")].position_rig_m.z() += 0.10;
  rig.markers[MarkerIndex(rig, "y0")].position_rig_m.y() += 0.10;
  rig.markers[MarkerIndex(rig, "g0")].position_rig_m.x() -= 0.10;
  const RigPoseEstimate e = EstimateRigPose(rig, s.true_cams, WindowOf(s, 3), {});
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.problem.rfind("inconsistent geometry: the best assignment leaves a ", 0), 0u) << e.problem;
}

TEST(RegistrationRobustness, BadOptionsFailWithTheField) {
  const SimSession& s = Session();
  RegistrationOptions options;
  options.max_motion_m = -1;
  const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, WindowOf(s, 0), options);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.problem, "registration options: max_motion_m must be finite and > 0");
}

}  // namespace
}  // namespace lightcap::reg
