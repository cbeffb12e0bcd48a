// The marker detector on witness frames rendered by the simulator from the default scenario (native builds only):
// every marker found, sub-pixel centroids against the exact silhouette, noise-consistent σ, no false markers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/core.hpp>

#include "edge/detect/marker_detector.h"
#include "sim/render/witness_renderer.h"
#include "sim/render/yuv.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"
#include "tests/testing/test_support.h"

namespace lightcap::edge {
namespace {

// Every third probe position of the default scenario: 10 rig poses × 6 witnesses.
constexpr int kProbeStep = 3;

struct Truth {
  int color_class = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // area centroid of the exact silhouette, pixels
  double area_px = 0.0;
};

struct Frame {
  std::string name;
  cv::Mat bgr;
  std::vector<Truth> truth;  // the markers a detector must find (fully in view, no other marker within 4 px)
  int num_markers = 0;       // rendered markers (some may be cut off or overlapping)
};

// Area and centroid of a simple polygon (shoelace).
double PolygonAreaCentroid(const std::vector<Eigen::Vector2d>& poly, Eigen::Vector2d* centroid) {
  double a2 = 0, cx = 0, cy = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    const double cross = p.x() * q.y() - q.x() * p.y();
    a2 += cross, cx += (p.x() + q.x()) * cross, cy += (p.y() + q.y()) * cross;
  }
  *centroid = Eigen::Vector2d(cx, cy) / (3.0 * a2);
  return 0.5 * std::abs(a2);
}

// The silhouette of a sphere (centre c_cam, radius r) in the camera: the tangent cone's boundary through the
// forward model, 2048 points. Empty when a point does not project.
std::vector<Eigen::Vector2d> Silhouette(const CameraIntrinsics& camera, const Eigen::Vector3d& c_cam, double r) {
  const double dist = c_cam.norm(), alpha = std::asin(r / dist);
  const Eigen::Vector3d axis = c_cam / dist, e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  std::vector<Eigen::Vector2d> poly;
  for (int k = 0; k < 2048; ++k) {
    const double phi = 2 * std::numbers::pi * k / 2048;
    const std::optional<Eigen::Vector2d> uv =
        Project(camera, std::cos(alpha) * axis + std::sin(alpha) * (std::cos(phi) * e1 + std::sin(phi) * e2));
    if (!uv) return {};
    poly.push_back(*uv);
  }
  return poly;
}

class DefaultScenario : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new sim::Scenario(sim::LoadScenario(lightcap::testing::SourceDir() / "sim/scenarios/default.yaml"));
    studio_ = new sim::GeneratedStudio(sim::GenerateStudio(*scenario_));
  }
  static void TearDownTestSuite() {
    delete studio_;
    delete scenario_;
  }
  static const std::vector<MarkerColorClass>& Classes() { return scenario_->studio.rig->color_classes; }

  // The witness frames of every kProbeStep-th probe, rendered with `noise` (seeded per frame from `seed`).
  static std::vector<Frame> RigFrames(const sim::SensorNoise& noise, uint64_t seed, int max_frames = 1 << 30) {
    std::vector<Frame> frames;
    const Rig& rig = *scenario_->studio.rig;
    for (const session::TruthCamera& cam : studio_->truth.cameras) {
      if (cam.role != CameraRole::kWitness) continue;
      for (std::size_t p = 0; p < studio_->truth.probes.size(); p += kProbeStep) {
        if (static_cast<int>(frames.size()) >= max_frames) return frames;
        const session::TruthProbe& probe = studio_->truth.probes[p];
        sim::WitnessSceneView scene;
        Frame f;
        f.name = cam.id + "/probe" + std::to_string(p);
        std::vector<std::pair<Eigen::Vector2d, double>> discs;  // centroid, equivalent radius, of every marker
        std::vector<Truth> candidates;
        for (const RigMarker& m : rig.markers) {
          const MarkerColorClass* cls = rig.FindColorClass(m.color_class);
          const Eigen::Vector3d p_world = probe.T_world_rig * m.position_rig_m;
          scene.markers.push_back({p_world, m.diameter_m, *cls->rgb_linear});
          const Eigen::Vector3d c_cam = cam.T_world_cam->Inverse() * p_world;
          if (c_cam.z() <= 0) continue;
          ++f.num_markers;
          const std::vector<Eigen::Vector2d> poly = Silhouette(cam.intrinsics, c_cam, 0.5 * m.diameter_m);
          if (poly.empty()) continue;
          Truth t;
          t.color_class = static_cast<int>(cls - rig.color_classes.data());
          t.area_px = PolygonAreaCentroid(poly, &t.centroid);
          const double radius = std::sqrt(t.area_px / std::numbers::pi);
          discs.push_back({t.centroid, radius});
          const bool inside = t.centroid.x() - radius > 4 && t.centroid.y() - radius > 4 &&
                              t.centroid.x() + radius < cam.intrinsics.width - 5 &&
                              t.centroid.y() + radius < cam.intrinsics.height - 5;
          candidates.push_back(inside ? t : Truth{-1});
        }
        for (std::size_t i = 0; i < candidates.size(); ++i) {
          bool alone = candidates[i].color_class >= 0;
          for (std::size_t j = 0; j < discs.size() && alone; ++j) {
            if (j != i && (discs[i].first - discs[j].first).norm() < discs[i].second + discs[j].second + 4) alone = false;
          }
          if (alone) f.truth.push_back(candidates[i]);
        }
        scene.background.texture_seed = 1 + p;
        f.bgr = sim::RenderWitnessFrame(cam.intrinsics, *cam.T_world_cam, scene, noise, seed + frames.size());
        frames.push_back(std::move(f));
      }
    }
    return frames;
  }

  static std::vector<MarkerDetection> DetectNv12(MarkerDetector& detector, const cv::Mat& bgr,
                                                 sim::YuvMatrix m = sim::YuvMatrix::kBt601Limited) {
    const std::vector<uint8_t> nv12 = sim::BgrToNv12(bgr, m);
    FrameView view;
    std::string why;
    EXPECT_TRUE(MakeFrameView(PixelFormat::kNv12, nv12.data(), nv12.size(), bgr.cols, bgr.rows, 0, &view, &why)) << why;
    std::vector<MarkerDetection> out;
    EXPECT_TRUE(detector.Detect(view, &out, &why)) << why;
    return out;
  }

  // The detection of class `t.color_class` nearest to the truth, or nullptr when none is within 2 px.
  static const MarkerDetection* Match(const std::vector<MarkerDetection>& found, const Truth& t) {
    const MarkerDetection* best = nullptr;
    double best_d = 2.0;
    for (const MarkerDetection& d : found) {
      const double e = (Eigen::Vector2d(d.x, d.y) - t.centroid).norm();
      if (d.color_class == t.color_class && e < best_d) best = &d, best_d = e;
    }
    return best;
  }

  static sim::Scenario* scenario_;
  static sim::GeneratedStudio* studio_;
};
sim::Scenario* DefaultScenario::scenario_ = nullptr;
sim::GeneratedStudio* DefaultScenario::studio_ = nullptr;

// Noise-free frames: every marker that is fully in view and apart from the others is found, with its colour,
// and nothing else is; centroids within 0.05 px RMS of the exact silhouette centroid (issue 7's bar), areas within
// 5 % (measured worst 3.9 %: the
// boundary blocks' coverage is estimated in the encoded domain, where the sRGB curve makes edge pixels non-linear).
TEST_F(DefaultScenario, NoiseFreeFramesGiveEveryMarkerWithSubPixelCentroids) {
  std::optional<MarkerDetector> detector = MarkerDetector::Create(Classes(), {}, nullptr);
  ASSERT_TRUE(detector);
  const std::vector<Frame> frames = RigFrames(sim::SensorNoise{}, 1);
  double sum2 = 0, worst = 0, worst_area = 0;
  int n = 0, extra = 0;
  for (const Frame& f : frames) {
    const std::vector<MarkerDetection> found = DetectNv12(*detector, f.bgr);
    for (const Truth& t : f.truth) {
      const MarkerDetection* d = Match(found, t);
      ASSERT_NE(d, nullptr) << f.name << ": no " << Classes()[t.color_class].name << " marker near "
                            << t.centroid.transpose();
      const double e = (Eigen::Vector2d(d->x, d->y) - t.centroid).norm();
      sum2 += e * e, ++n, worst = std::max(worst, e);
      worst_area = std::max(worst_area, std::abs(d->area_px / t.area_px - 1));
      EXPECT_GT(d->quality, 0.8) << f.name;
    }
    // At most the rendered markers (cut-off or overlapping ones may or may not be reported, never more).
    extra += std::max(0, static_cast<int>(found.size()) - f.num_markers);
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("%zu frames, %d markers: centroid RMS %.4f px, worst %.4f px, worst area error %.2f %%\n",
              frames.size(), n, rms, worst, 100 * worst_area);
  EXPECT_GT(n, 100);
  EXPECT_LE(rms, 0.05);
  EXPECT_LE(worst_area, 0.05);
  EXPECT_EQ(extra, 0);
}


// With the scenario's sensor noise (read σ 1.5 DN, shot gain 0.05 DN per DN): each centroid scatters about its
// noise-free value with the σ the detector reports. The detector propagates the noise of its boundary weights
// (Var x̄ = Σ σ_w²·(x − x̄)² / W², σ_w from the chroma and luma noise it measures in the background ring), so
// over n = markers × seeds draws z = Σ |e − e₀|² / σ_noise² (e₀ the noise-free error, σ_noise² = σ² − floor²)
// is χ² with 2n degrees of freedom if the σ is right. Bounds: the χ² 99.9 % interval (±3.3·√(2/2n)) widened by
// the σ estimate's own error — the MAD of ~40 ring blocks per marker has a relative error of 1.17/√40 ≈ 18 %
// per marker, ~4 % on the mean over the markers, i.e. ±8 % on σ² — and by what the propagation leaves out: the
// noise of the references (κ, the local background; + a few %), the shot noise mixed linearly in the coverage
// between the ring's and the interior's (± ~25 %: the interior's luma spread also holds the shading's gradient).
// Whole error budget: z / 2n within [0.6, 1.5].
TEST_F(DefaultScenario, NoisyCentroidsScatterWithTheReportedSigma) {
  std::optional<MarkerDetector> detector = MarkerDetector::Create(Classes(), {}, nullptr);
  ASSERT_TRUE(detector);
  const sim::SensorNoise noise = scenario_->noise.sensor.witness;
  ASSERT_GT(noise.read_sigma, 0.0);
  constexpr int kFrames = 8, kSeeds = 10;
  const std::vector<Frame> clean = RigFrames(sim::SensorNoise{}, 1, kFrames);
  std::vector<std::vector<MarkerDetection>> reference;
  for (const Frame& f : clean) reference.push_back(DetectNv12(*detector, f.bgr));
  double z = 0, sum2 = 0, sum2_clean = 0, sigma2 = 0;
  int n = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const std::vector<Frame> frames = RigFrames(noise, 1000 + 97 * seed, kFrames);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::vector<MarkerDetection> found = DetectNv12(*detector, frames[i].bgr);
      for (const Truth& t : frames[i].truth) {
        const MarkerDetection* d = Match(found, t);
        const MarkerDetection* d0 = Match(reference[i], t);
        ASSERT_NE(d, nullptr) << frames[i].name << " seed " << seed << ": marker lost in the noise";
        ASSERT_NE(d0, nullptr);
        const double floor =
            MarkerDetector::ModelSigmaPx(ChromaSiting::kCentre, 2.0 * std::sqrt(d->area_px / std::numbers::pi));
        const double s2 = d->sigma_px * d->sigma_px - floor * floor;
        ASSERT_GT(s2, 0.0) << "a noisy frame must give a σ above the floor";
        const Eigen::Vector2d e(d->x - t.centroid.x(), d->y - t.centroid.y());
        const Eigen::Vector2d e0(d0->x - t.centroid.x(), d0->y - t.centroid.y());
        z += (e - e0).squaredNorm() / s2;
        sum2 += e.squaredNorm(), sum2_clean += e0.squaredNorm(), sigma2 += d->sigma_px * d->sigma_px;
        ++n;
      }
    }
  }
  const double ratio = z / (2.0 * n);
  const double rms = std::sqrt(sum2 / n), rms_clean = std::sqrt(sum2_clean / n), sigma_rms = std::sqrt(sigma2 / n);
  std::printf("%d noisy detections: z/2n = %.3f; centroid RMS %.4f px (noise-free %.4f), RMS reported sigma %.4f px\n",
              n, ratio, rms, rms_clean, sigma_rms);
  EXPECT_GT(n, 200);
  EXPECT_GT(ratio, 0.6);
  EXPECT_LT(ratio, 1.5);
  // And the total error is what bias and noise make together: RMS² ≈ RMS₀² + 2·σ_noise² (2 axes), within the
  // same budget.
  EXPECT_LT(rms * rms, 1.5 * (rms_clean * rms_clean + 2 * (sigma_rms * sigma_rms)));
}

// Marker-free frames, the calibration views (background and pattern board only, with sensor noise): no marker.
TEST_F(DefaultScenario, MarkerFreeFramesGiveNoMarker) {
  std::optional<MarkerDetector> detector = MarkerDetector::Create(Classes(), {}, nullptr);
  ASSERT_TRUE(detector);
  int frames = 0, false_markers = 0;
  for (const session::TruthCamera& cam : studio_->truth.cameras) {
    if (cam.role != CameraRole::kWitness) continue;
    for (std::size_t v = 0; v < studio_->truth.views.size(); v += 20) {
      sim::WitnessSceneView scene;
      scene.pattern = sim::PatternView{studio_->truth.pattern, studio_->truth.views[v].T_world_pattern};
      scene.background.texture_seed = 7 + v;
      const cv::Mat bgr =
          sim::RenderWitnessFrame(cam.intrinsics, *cam.T_world_cam, scene, scenario_->noise.sensor.witness, 5 + v);
      false_markers += static_cast<int>(DetectNv12(*detector, bgr).size());
      ++frames;
    }
  }
  std::printf("%d marker-free frames: %d false markers\n", frames, false_markers);
  EXPECT_GE(frames, 40);
  EXPECT_EQ(false_markers, 0);
}

// The same frame as BGR, NV12 and I420 (and NV12 with padded rows) gives the same markers: the BGR path converts
// exactly as sim::BgrToNv12, and the chroma layouts are read alike. Also for the BT.709 and full-range matrices.
TEST_F(DefaultScenario, BgrNv12AndI420PathsAgree) {
  const std::vector<Frame> frames = RigFrames(scenario_->noise.sensor.witness, 3, 4);
  const std::pair<sim::YuvMatrix, YuvMatrix> matrices[] = {{sim::YuvMatrix::kBt601Limited, YuvMatrix::kBt601Limited},
                                                           {sim::YuvMatrix::kBt709Limited, YuvMatrix::kBt709Limited},
                                                           {sim::YuvMatrix::kBt601Full, YuvMatrix::kBt601Full}};
  int compared = 0;
  for (const auto& [sim_matrix, matrix] : matrices) {
    MarkerDetectorOptions options;
    options.matrix = matrix;
    std::optional<MarkerDetector> detector = MarkerDetector::Create(Classes(), options, nullptr);
    ASSERT_TRUE(detector);
    for (const Frame& f : frames) {
      const int w = f.bgr.cols, h = f.bgr.rows;
      std::string why;
      FrameView view;
      std::vector<MarkerDetection> from_bgr, from_i420, from_padded;
      ASSERT_TRUE(MakeFrameView(PixelFormat::kBgr, f.bgr.data, f.bgr.total() * 3, w, h, f.bgr.step, &view, &why));
      ASSERT_TRUE(detector->Detect(view, &from_bgr, &why)) << why;
      const std::vector<uint8_t> i420 = sim::BgrToI420(f.bgr, sim_matrix);
      ASSERT_TRUE(MakeFrameView(PixelFormat::kI420, i420.data(), i420.size(), w, h, 0, &view, &why));
      ASSERT_TRUE(detector->Detect(view, &from_i420, &why)) << why;
      const std::vector<uint8_t> nv12 = sim::BgrToNv12(f.bgr, sim_matrix);
      const std::size_t stride = w + 64;
      std::vector<uint8_t> padded(stride * h * 3 / 2, 0xAB);
      for (int r = 0; r < h * 3 / 2; ++r) std::copy_n(&nv12[static_cast<std::size_t>(r) * w], w, &padded[r * stride]);
      ASSERT_TRUE(MakeFrameView(PixelFormat::kNv12, padded.data(), padded.size(), w, h, stride, &view, &why));
      ASSERT_TRUE(detector->Detect(view, &from_padded, &why)) << why;
      const std::vector<MarkerDetection> from_nv12 = DetectNv12(*detector, f.bgr, sim_matrix);
      ASSERT_FALSE(from_nv12.empty()) << f.name;
      for (const std::vector<MarkerDetection>* other : {&from_bgr, &from_i420, &from_padded}) {
        ASSERT_EQ(other->size(), from_nv12.size()) << f.name << " " << YuvMatrixName(matrix);
        for (std::size_t k = 0; k < from_nv12.size(); ++k) {
          EXPECT_EQ((*other)[k].color_class, from_nv12[k].color_class);
          EXPECT_EQ((*other)[k].x, from_nv12[k].x);  // the same bytes in, the same arithmetic: bit-identical
          EXPECT_EQ((*other)[k].y, from_nv12[k].y);
          EXPECT_EQ((*other)[k].area_px, from_nv12[k].area_px);
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 30);
}

}  // namespace
}  // namespace lightcap::edge
