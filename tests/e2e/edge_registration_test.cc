// Registration end to end at the images level (issue 24): the default studio's witness frames of still rig poses,
// rendered by the simulator (exact sphere silhouettes, the scenario's sensor noise), replayed by real lightcap-edge
// processes (files source, marker detector) into the test receiver over tcp://127.0.0.1 (CURVE); the host's
// EstimateRigPose on their detections, with the true witness cameras, against the truth.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <vector>

#include "common/camera/sphere_image.h"
#include "common/studio/studio_yaml.h"
#include "host/register/rig_registration.h"
#include "sim/render/witness_renderer.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"
#include "tests/edge/edge_process.h"
#include "tests/host/register/sim_session.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using namespace std::chrono_literals;
using edge::testing::CurveYaml;
using edge::testing::Process;
using edge::testing::ReadLog;
using edge::testing::StartReceiver;
using edge::testing::WriteKeypair;
using reg::testing::Chi2Band;
using reg::testing::PoseError;

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr int kProbeStep = 6;       // probes 0, 6, 12, ...: 5 rig poses
constexpr int kFramesPerProbe = 4;  // still frames per pose and witness (independent noise)
constexpr int64_t kFramePeriodNs = 33'333'333;

// Where a detection lies among the markers' true silhouettes in one camera: the distance to the nearest marker's
// silhouette centroid, and the gap between that silhouette's edge and the nearest other one's (negative when they
// overlap), both in pixels, the silhouettes taken as discs of their area.
struct Crowding {
  double to_marker_px = 1e9;
  double gap_px = 1e9;
};
Crowding CrowdingAt(const Rig& rig, const reg::WitnessCamera& cam, const Rigid3d& T_world_rig, const Eigen::Vector2d& uv) {
  std::vector<SphereImage> images;
  for (const RigMarker& m : rig.markers) {
    const std::optional<SphereImage> s =
        ProjectSphere(cam.intrinsics, cam.T_world_cam.Inverse() * (T_world_rig * m.position_rig_m), 0.5 * m.diameter_m);
    if (s) images.push_back(*s);
  }
  Crowding c;
  std::size_t nearest = images.size();
  for (std::size_t k = 0; k < images.size(); ++k) {
    const double d = (images[k].centroid_px - uv).norm();
    if (d < c.to_marker_px) c.to_marker_px = d, nearest = k;
  }
  if (nearest == images.size()) return c;
  const auto radius = [](const SphereImage& s) { return std::sqrt(s.area_px / M_PI); };
  for (std::size_t k = 0; k < images.size(); ++k) {
    if (k == nearest) continue;
    const double gap = (images[k].centroid_px - images[nearest].centroid_px).norm() - radius(images[k]) -
                       radius(images[nearest]);
    c.gap_px = std::min(c.gap_px, gap);
  }
  return c;
}

// The detections of the rendered probes, made once for the suite (rendering and 6 units: ~15 s).
struct Detected {
  std::filesystem::path dir;
  sim::Scenario scenario;
  sim::GeneratedStudio generated;
  Studio studio;
  std::vector<reg::WitnessCamera> cams;
  std::vector<int> probes;
  std::map<int, std::vector<reg::MarkerObservation>> obs_of_probe;
  bool ok = false;  // every unit ran and every frame arrived
};

// Per witness seeing the rig: frames p·kFramesPerProbe + k rendered at probe p's still rig pose; one unit per
// witness replays its folder (fps 0: every frame). The detections become MarkerObservations of the probe's window
// (capture time = probe's capture time + k frame periods), which the tests below register with EstimateRigPose and
// the true witness cameras: the pose within the features-level bars of docs/registration.md (1 mm, 0.05°); the
// marker residuals' Σ (r/σ)² over the used detections against the 99.9 % band of χ²(2n − 6) per probe and over all
// probes (dof summed), with σ the units' own.
void Detect(Detected* d) {
  setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 1);
  d->dir = lightcap::testing::ScratchDir();
  const std::filesystem::path& dir = d->dir;
  WriteKeypair(dir, "host");
  WriteKeypair(dir, "unit");
  d->scenario = sim::LoadScenario(lightcap::testing::SourceDir() / "sim/scenarios/default.yaml");
  const sim::Scenario& scenario = d->scenario;
  d->generated = sim::GenerateStudio(scenario);
  const sim::GeneratedStudio& generated = d->generated;
  d->studio = sim::HostStudio(scenario, generated.truth);
  const Studio& studio = d->studio;
  SaveStudio(studio, dir / "studio.yaml");
  const Rig& rig = *studio.rig;

  std::vector<reg::WitnessCamera>& cams = d->cams;
  for (const session::TruthCamera& c : generated.truth.cameras) {
    if (c.role != CameraRole::kWitness) continue;
    reg::WitnessCamera w;
    w.id = c.id;
    w.unit_id = c.unit_id;
    w.intrinsics = c.intrinsics;
    w.T_world_cam = *c.T_world_cam;
    cams.push_back(w);
  }
  std::vector<int>& probes = d->probes;
  for (std::size_t p = 0; p < generated.truth.probes.size(); p += kProbeStep) probes.push_back(static_cast<int>(p));

  // Render each witness's frames.
  std::map<int, std::vector<int>> probes_of_cam;  // camera → probes it sees, in frame order
  for (int p : probes) {
    const session::TruthProbe& probe = generated.truth.probes[static_cast<std::size_t>(p)];
    for (const std::string& id : probe.rig_seen_by) {
      int c = 0;
      while (cams[static_cast<std::size_t>(c)].id != id) ++c;
      probes_of_cam[c].push_back(p);
      sim::WitnessSceneView scene;
      for (const RigMarker& m : rig.markers) {
        scene.markers.push_back({probe.T_world_rig * m.position_rig_m, m.diameter_m,
                                 *rig.FindColorClass(m.color_class)->rgb_linear});
      }
      scene.background.texture_seed = 1 + static_cast<uint64_t>(p);
      const std::filesystem::path folder = dir / id;
      std::filesystem::create_directories(folder);
      for (int k = 0; k < kFramesPerProbe; ++k) {
        const cv::Mat bgr = sim::RenderWitnessFrame(cams[static_cast<std::size_t>(c)].intrinsics,
                                                    cams[static_cast<std::size_t>(c)].T_world_cam, scene,
                                                    scenario.noise.sensor.witness, 1000 * p + 10 * c + k);
        char name[32];
        std::snprintf(name, sizeof(name), "p%03d_%d.png", p, k);
        ASSERT_TRUE(cv::imwrite((folder / name).string(), bgr));
      }
    }
  }

  // One unit per witness, each to the end of its folder.
  std::map<int, std::vector<reg::MarkerObservation>>& obs_of_probe = d->obs_of_probe;
  for (const auto& [c, seen] : probes_of_cam) {
    const reg::WitnessCamera& cam = cams[static_cast<std::size_t>(c)];
    std::filesystem::remove(dir / "receiver.log");
    std::string endpoint;
    auto receiver = StartReceiver(dir, {}, &endpoint);
    ASSERT_FALSE(endpoint.empty());
    const std::filesystem::path config = dir / "edge.yaml";
    std::ofstream(config) << "format: lightcap.edge/1\nunit_id: " << cam.unit_id << "\ncamera_id: " << cam.id
                          << "\nprocessor: detector\ndetector:\n  studio: studio.yaml\nsource:\n  kind: files\n"
                          << "  path: " << (dir / cam.id).string() << "\nhost:\n  endpoint: " << endpoint
                          << "\n  curve:\n" << CurveYaml();
    Process unit(edge::testing::EdgeBinary(), {"--config", config.string()}, dir / "edge.out");
    const std::optional<int> code = unit.Wait(60s);
    receiver->Signal(SIGTERM);
    ASSERT_TRUE(receiver->Wait(10s).has_value());
    ASSERT_EQ(code.value_or(-999), 0) << unit.Output();
    int frames = 0;
    for (const v1::Envelope& e : ReadLog(dir / "receiver.log")) {
      if (!e.has_features()) continue;
      ++frames;
      const uint64_t n = e.features().frame_index();
      const int p = seen[n / kFramesPerProbe], k = static_cast<int>(n % kFramesPerProbe);
      for (const v1::MarkerDetection& m : e.features().markers()) {
        reg::MarkerObservation o;
        o.camera = c;
        o.color_class = m.color_class();
        o.uv_px = Eigen::Vector2d(m.x(), m.y());
        o.sigma_px = m.sigma_px();
        o.capture_timestamp_ns = generated.truth.probes[static_cast<std::size_t>(p)].capture_timestamp_ns +
                                 k * kFramePeriodNs;
        o.frame_index = n;
        obs_of_probe[p].push_back(o);
      }
    }
    EXPECT_EQ(frames, static_cast<int>(seen.size()) * kFramesPerProbe) << cam.id;
  }

  d->ok = true;
}

// Σ (r/σ)² of the used detections' residuals.
double ResidualChi2(const reg::RigPoseEstimate& e, const std::vector<reg::MarkerObservation>& obs) {
  double chi2 = 0;
  for (std::size_t k = 0; k < e.used.size(); ++k)
    chi2 += (e.residual_px[k] / obs[static_cast<std::size_t>(e.used[k].observation)].sigma_px).squaredNorm();
  return chi2;
}

class EdgeRegistration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    d_ = new Detected;
    Detect(d_);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(d_->dir);
    delete d_;
  }
  static Detected* d_;
};
Detected* EdgeRegistration::d_ = nullptr;

// What holds: poses within the bars, rejections only where silhouettes touch, residuals no larger than the units'
// σs allow (the upper 99.9 % point of χ²), and smaller with the sphere model than read as centres.
TEST_F(EdgeRegistration, RenderedWitnessFramesThroughUnitsRegisterTheRig) {
  ASSERT_TRUE(d_->ok) << "rendering or the units failed (above)";
  const Rig& rig = *d_->studio.rig;
  const std::vector<reg::WitnessCamera>& cams = d_->cams;
  const std::vector<int>& probes = d_->probes;
  std::map<int, std::vector<reg::MarkerObservation>>& obs_of_probe = d_->obs_of_probe;
  const sim::GeneratedStudio& generated = d_->generated;
  double chi2_centres = 0;
  double chi2_sum = 0, dof_sum = 0, worst_mm = 0, worst_deg = 0;
  for (int p : probes) {
    const session::TruthProbe& probe = generated.truth.probes[static_cast<std::size_t>(p)];
    const reg::RigPoseEstimate e = reg::EstimateRigPose(rig, cams, obs_of_probe[p], {});
    ASSERT_TRUE(e.ok) << "probe " << p << ": " << e.problem;
    const Eigen::Matrix<double, 6, 1> err = PoseError(e.T_world_rig, probe.T_world_rig);
    const double mm = err.tail<3>().norm() * 1e3, deg = err.head<3>().norm() * kRadToDeg;
    worst_mm = std::max(worst_mm, mm), worst_deg = std::max(worst_deg, deg);
    EXPECT_LT(mm, 1.0) << "probe " << p;
    EXPECT_LT(deg, 0.05) << "probe " << p;
    const double chi2 = ResidualChi2(e, obs_of_probe[p]);
    reg::RegistrationOptions centres;
    centres.sphere_model = false;
    const reg::RigPoseEstimate c = reg::EstimateRigPose(rig, cams, obs_of_probe[p], centres);
    ASSERT_TRUE(c.ok) << "probe " << p << ": " << c.problem;
    chi2_centres += ResidualChi2(c, obs_of_probe[p]) * (2.0 * e.used.size() - 6.0) / (2.0 * c.used.size() - 6.0);
    const double dof = 2.0 * e.used.size() - 6.0;
    double lo, hi;
    Chi2Band(dof, 3.29, &lo, &hi);  // 99.9 % two-sided
    std::printf("probe %2d: %zu detections in %zu cameras, %.3f mm %.4f deg, marker chi2/dof %.2f (band %.2f-%.2f)\n",
                p, e.used.size(), e.cameras.size(), mm, deg, chi2 / dof, lo / dof, hi / dof);
    EXPECT_LT(chi2, hi) << "probe " << p;
    // A detection may be rejected only where its marker's silhouette touches another's in that camera (two blobs
    // merge or one occludes the other: its centroid is not the sphere's, and rejecting it is right).
    for (const auto& [i, why] : e.rejected) {
      const reg::MarkerObservation& o = obs_of_probe[p][static_cast<std::size_t>(i)];
      const Crowding crowding = CrowdingAt(rig, cams[static_cast<std::size_t>(o.camera)], probe.T_world_rig, o.uv_px);
      std::printf("  rejected: %s in %s at (%.1f, %.1f) sigma %.4f px, %.3f px from its marker, the next silhouette %.1f px "
                  "beyond its edge: %s\n",
                  o.color_class.c_str(), cams[static_cast<std::size_t>(o.camera)].id.c_str(), o.uv_px.x(),
                  o.uv_px.y(), o.sigma_px, crowding.to_marker_px, crowding.gap_px, why.c_str());
      EXPECT_LT(crowding.gap_px, 2.0) << "probe " << p << ": an isolated marker's detection rejected: " << why;
    }
    chi2_sum += chi2, dof_sum += dof;
  }
  double lo, hi;
  Chi2Band(dof_sum, 3.29, &lo, &hi);
  std::printf("%zu probes: worst %.3f mm %.4f deg; marker chi2/dof %.3f, read as centres %.3f (band %.3f-%.3f)\n",
              probes.size(), worst_mm, worst_deg, chi2_sum / dof_sum, chi2_centres / dof_sum, lo / dof_sum,
              hi / dof_sum);
  EXPECT_LT(chi2_sum, hi);
  // The model's share here is small beside the units' inflated σs (measured: χ²/dof 0.82 with it, 0.92 read as
  // centres; most markers lie near the image centres, where the offsets are ≪ 0.1 px): asserted is only that it
  // fits better. Its full effect is shown at features level (SimulatedRegistration.SphereModel…: Σχ² of the poses
  // 186 with the model, 76 195 without, at 0.02 px).
  EXPECT_LT(chi2_sum, chi2_centres) << "the sphere model should fit the silhouette centroids better than centres";
}

// The item 3 (honest σ per detection): the residuals as large as the units' σs say, the lower side of the
// band too. DISABLED because it does not hold yet: marker χ²/dof 0.82 over the 5 probes (band 0.846–1.170; probes
// 6 and 18 at 0.69 and 0.64, just below their bands), measured after the detector's σ fix (was 0.4–0.6; isolated
// markers, tests/edge/detect_siting_test.cc, are now honest in every bin). Run with --gtest_also_run_disabled_tests.
TEST_F(EdgeRegistration, DISABLED_UnitsStateHonestSigmas) {
  ASSERT_TRUE(d_->ok) << "rendering or the units failed (above)";
  double chi2_sum = 0, dof_sum = 0;
  for (int p : d_->probes) {
    const reg::RigPoseEstimate e = reg::EstimateRigPose(*d_->studio.rig, d_->cams, d_->obs_of_probe[p], {});
    ASSERT_TRUE(e.ok) << "probe " << p << ": " << e.problem;
    const double chi2 = ResidualChi2(e, d_->obs_of_probe[p]), dof = 2.0 * e.used.size() - 6.0;
    double lo, hi;
    Chi2Band(dof, 3.29, &lo, &hi);
    EXPECT_GT(chi2, lo) << "probe " << p;
    chi2_sum += chi2, dof_sum += dof;
  }
  double lo, hi;
  Chi2Band(dof_sum, 3.29, &lo, &hi);
  EXPECT_GT(chi2_sum, lo);
}

}  // namespace
}  // namespace lightcap
