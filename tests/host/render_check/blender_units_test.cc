// Blender's units and conventions measured (docs/exports.md "Blender"): one spot light of known candela 2.5 m above
// a Lambertian floor of known albedo, exported by lightcap's own writers, imported by Blender 3.4's glTF importer
// and rendered by Cycles into a linear EXR, read back here. Skips, visibly, where Blender is not installed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <utility>

#include "common/io/text_file.h"
#include "host/export/export_scene.h"
#include "host/export/gltf_writer.h"
#include "host/export/ies_writer.h"
#include "host/export/spot_cone.h"
#include "host/render_check/blender_lights.h"
#include "host/render_check/render_check.h"
#include "tests/host/render_check/blender_testing.h"
#include "tests/testing/test_support.h"

namespace lightcap::render_check {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kHeight = 2.5, kCandela = 1000.0, kCutoffDeg = 35.0, kAlbedo = 0.5, kSide = 6.0;
constexpr int kPixels = 121;  // odd: the centre pixel lies under the light

struct UnitScene {
  fs::path dir;
  exporter::ExportLight light;
  json result;
  cv::Mat gltf, ies, gltf_seed1;  // floor radiance, row 0 at the top (largest y)
};

exporter::ExportLight OneLight() {
  exporter::ExportLight l;
  l.id = "L00";
  l.position_m = {0, 0, kHeight};
  l.direction = {0, 0, -1};
  l.k2 = kCandela;
  l.cutoff_rad = kCutoffDeg * kDeg;
  l.k1 = -l.k2 / (l.cutoff_rad * l.cutoff_rad);
  l.beam_angle_deg = 2 * std::sqrt(-l.k2 / (2 * l.k1)) / kDeg;
  l.intensity = kCandela;
  l.cone = exporter::FitSpotCone(l.cutoff_rad);
  return l;
}

json Job(const fs::path& dir, const fs::path& out, int seed) {
  return {{"format", "lightcap.render_check_job/1"}, {"out_dir", out.string()}, {"samples", 1}, {"seed", seed},
          {"light_radius_m", 0.0},
          {"floor", {{"albedo", kAlbedo}, {"centre_m", {0, 0}}, {"size_m", {kSide, kSide}}, {"pixels", {kPixels, kPixels}}}},
          {"sets", json::array({{{"id", "unit"}, {"gltf", (dir / "lights.gltf").string()},
                                 {"ies_dir", (dir / "ies").string()}, {"paths", {"gltf", "ies"}}}})}};
}

cv::Mat Floor(const fs::path& out, const std::string& path) {
  return ReadExr(out / ("unit_" + path + "_floor_L00.exr"));
}

const UnitScene& Scene() {
  static const UnitScene s = [] {
    UnitScene u;
    u.dir = lightcap::testing::ScratchDir();
    u.light = OneLight();
    exporter::ExportScene scene;
    scene.session_name = "units";
    scene.photometric = true;
    scene.lights = {u.light};
    exporter::WriteGltf(scene, u.dir / "lights.gltf");
    fs::create_directories(u.dir / "ies");
    exporter::WriteIesFiles(scene, u.dir / "ies");
    for (int seed : {0, 1}) {
      const fs::path out = u.dir / ("out" + std::to_string(seed));
      const fs::path job = u.dir / ("job" + std::to_string(seed) + ".json");
      WriteTextFileAtomically(job, Job(u.dir, out, seed).dump());
      const auto r = lightcap::testing::RunCommand(testing::BlenderCommand(job));
      EXPECT_EQ(r.exit_code, 0) << r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0);
      if (r.exit_code != 0) return u;
      if (seed == 0) {
        u.result = json::parse(ReadTextFile(out / "result.json"));
        u.gltf = Floor(out, "gltf");
        u.ies = Floor(out, "ies");
      } else {
        u.gltf_seed1 = Floor(out, "gltf");
      }
    }
    return u;
  }();
  return s;
}

// The floor point of pixel (column c, row r from the top).
Eigen::Vector3d PixelPoint(int c, int r) {
  const double cell = kSide / kPixels;
  return {-kSide / 2 + (c + 0.5) * cell, kSide / 2 - (r + 0.5) * cell, 0.0};
}

double Phi(const Eigen::Vector3d& p) { return std::atan2(std::hypot(p.x(), p.y()), kHeight); }

// Where Cycles samples a pixel: its centre within ± half the pixel filter (render_check.py: a box 0.01 px wide,
// one sample), i.e. ±0.005 px in x and y.
constexpr double kFilterHalfWidthM = 0.005 * kSide / kPixels;
// float32 radiance and light energy: 1e-5 relative.
constexpr double kFloat = 1e-5;

// The range of `model` over a pixel's filter footprint (its centre and the four corners of the ±0.005 px square:
// the models here are monotone in x and y over so small a square), widened by kFloat.
template <typename Model>
std::pair<double, double> FootprintRange(const Eigen::Vector3d& p, Model model) {
  double lo = model(p), hi = lo;
  for (double dx : {-kFilterHalfWidthM, kFilterHalfWidthM})
    for (double dy : {-kFilterHalfWidthM, kFilterHalfWidthM}) {
      const double m = model(Eigen::Vector3d(p.x() + dx, p.y() + dy, 0.0));
      lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
  return {lo * (1 - kFloat), hi * (1 + kFloat)};
}

// I(φ)·cos(incidence)/d² for a light straight down: I(φ)·h/d³.
double FloorIlluminance(const Eigen::Vector3d& p, double intensity) {
  const double d = std::sqrt(p.squaredNorm() + kHeight * kHeight);
  return intensity * kHeight / (d * d * d);
}

#define REQUIRE_SCENE()                                                       \
  LIGHTCAP_REQUIRE_BLENDER();                                                 \
  const UnitScene& s = Scene();                                               \
  ASSERT_FALSE(s.gltf.empty()) << "Blender did not render (see above)";       \
  ASSERT_EQ(s.gltf.rows, kPixels);                                            \
  ASSERT_EQ(s.gltf.cols, kPixels)

TEST(BlenderUnits, TheImporterTurnsCandelaIntoWattsAndKeepsTheCone) {
  REQUIRE_SCENE();
  const json& l = s.result["sets"][0]["lights"][0];
  ASSERT_EQ(s.result["sets"][0]["lights"].size(), 1u);
  EXPECT_EQ(l["type"], "SPOT");
  // Blender stores the energy as a float: 1e-6 relative.
  EXPECT_NEAR(l["energy_w"].get<double>() / BlenderWattsFromCandela(kCandela), 1.0, 1e-6);
  EXPECT_NEAR(l["outer_cone_deg"].get<double>(), s.light.cone.outer_rad / kDeg, 1e-4);
  EXPECT_NEAR(l["inner_cone_deg"].get<double>(), s.light.cone.inner_rad / kDeg, 1e-4);
  const Eigen::Vector3d d(l["direction"][0], l["direction"][1], l["direction"][2]);
  EXPECT_LT(std::acos(std::min(1.0, -d.z())) / kDeg, 1e-3) << d.transpose();
  EXPECT_NEAR(l["position_m"][2].get<double>(), kHeight, 1e-6);
  // What the importer leaves as the light's size: Blender's default 0.25 m sphere (the check renders points).
  EXPECT_NEAR(l["imported_radius_m"].get<double>(), 0.25, 1e-6);
}

TEST(BlenderUnits, OnTheAxisTheFloorGetsICandelaOverHSquaredLux) {
  REQUIRE_SCENE();
  const double e = IlluminanceFromRadiance(s.gltf.at<double>(kPixels / 2, kPixels / 2), kAlbedo);
  std::printf("on the axis: %.6f lx rendered, %.6f lx = I/h² (glTF); IES path %.6f lx\n", e,
              kCandela / (kHeight * kHeight), IlluminanceFromRadiance(s.ies.at<double>(kPixels / 2, kPixels / 2), kAlbedo));
  // float32 light energy and EXR: 1e-5 relative (the floor is flat at the axis: the filter footprint adds nothing).
  EXPECT_NEAR(e / (kCandela / (kHeight * kHeight)), 1.0, kFloat);
  EXPECT_NEAR(IlluminanceFromRadiance(s.ies.at<double>(kPixels / 2, kPixels / 2), kAlbedo) / e, 1.0, 1e-4);
  // The pixel grid is centred: the neighbours 7 px left/right and above/below are equal, up to where in its
  // ±0.005 px footprint each pixel was sampled: |d ln E/dx| = 3x/d² at x = 7 px, twice (one shift each way).
  const double x = 7 * kSide / kPixels;
  const double shift = 2 * 3 * x / (x * x + kHeight * kHeight) * kFilterHalfWidthM + 2 * kFloat;
  EXPECT_NEAR(s.gltf.at<double>(kPixels / 2, kPixels / 2 - 7) / s.gltf.at<double>(kPixels / 2, kPixels / 2 + 7), 1, shift);
  EXPECT_NEAR(s.gltf.at<double>(kPixels / 2 - 7, kPixels / 2) / s.gltf.at<double>(kPixels / 2 + 7, kPixels / 2), 1, shift);
}

TEST(BlenderUnits, CyclesSpotFallOffIsCosineTimesSmoothstepNotTheGltfReference) {
  REQUIRE_SCENE();
  const BlenderSpot spot = BlenderSpotFromGltf(s.light.cone.inner_rad, s.light.cone.outer_rad);
  const double peak = kCandela / (kHeight * kHeight);
  double max_rel_blender = 0, max_off_gltf = 0, max_off_quadratic = 0;
  int compared = 0, outside = 0;
  for (int r = 0; r < kPixels; ++r)
    for (int c = 0; c < kPixels; ++c) {
      const Eigen::Vector3d p = PixelPoint(c, r);
      const double phi = Phi(p);
      const double rendered = IlluminanceFromRadiance(s.gltf.at<double>(r, c), kAlbedo);
      const double blender = FloorIlluminance(p, kCandela * BlenderSpotAttenuation(phi, spot));
      const double gltf = FloorIlluminance(
          p, kCandela * exporter::GltfSpotAttenuation(phi, s.light.cone.inner_rad, s.light.cone.outer_rad));
      max_off_gltf = std::max(max_off_gltf, std::abs(rendered - gltf) / peak);
      max_off_quadratic = std::max(max_off_quadratic, std::abs(rendered - FloorIlluminance(p, s.light.IntensityAt(phi))) / peak);
      if (blender < 0.01 * peak) {
        EXPECT_LT(rendered, 0.0101 * peak) << "lit outside Blender's cone at " << p.transpose();
        continue;
      }
      ++compared;
      max_rel_blender = std::max(max_rel_blender, std::abs(rendered - blender) / blender);
      // Where the fall-off is steep (the cone's toe) the ±0.005 px sampling footprint matters: the rendered
      // value must lie in the formula's range over it.
      const auto [lo, hi] = FootprintRange(p, [&](const Eigen::Vector3d& q) {
        return FloorIlluminance(q, kCandela * BlenderSpotAttenuation(Phi(q), spot));
      });
      if ((rendered < lo || rendered > hi) && ++outside <= 5) {
        ADD_FAILURE() << "at " << p.transpose() << ": rendered " << rendered << " lx, Cycles' formula " << lo << "–"
                      << hi << " lx over the pixel's footprint";
      }
    }
  std::printf("glTF path, %d floor pixels ≥ 1 %% of the peak: vs Cycles' spot formula max %.2e relative (%d outside "
              "its range over the pixel's ±0.005 px footprint); the glTF reference formula is off by up to %.2f %% of "
              "the peak, the quadratic fall-off by %.2f %%\n",
              compared, max_rel_blender, outside, 100 * max_off_gltf, 100 * max_off_quadratic);
  EXPECT_GT(compared, 1000);
  EXPECT_EQ(outside, 0);
  // Blender does not implement KHR_lights_punctual's reference fall-off (the cone fit's assumption): measured.
  EXPECT_GT(max_off_gltf, 0.02);
}

TEST(BlenderUnits, AnIesShapedLightRendersTheQuadraticFallOff) {
  REQUIRE_SCENE();
  EXPECT_GT(s.result["ies_fac_per_candela"].get<double>(), 0.0);
  const double peak = kCandela / (kHeight * kHeight);
  double max_rel = 0, max_of_peak = 0;
  int compared = 0;
  for (int r = 0; r < kPixels; ++r)
    for (int c = 0; c < kPixels; ++c) {
      const Eigen::Vector3d p = PixelPoint(c, r);
      const double model = FloorIlluminance(p, s.light.IntensityAt(Phi(p)));
      const double rendered = IlluminanceFromRadiance(s.ies.at<double>(r, c), kAlbedo);
      max_of_peak = std::max(max_of_peak, std::abs(rendered - model) / peak);
      if (model < 0.1 * peak) continue;
      ++compared;
      max_rel = std::max(max_rel, std::abs(rendered - model) / model);
    }
  std::printf("IES path (Cycles' IES Fac %.7f per cd, divided out), %d pixels ≥ 10 %% of the peak: max %.3f %% "
              "relative; anywhere %.3f %% of the peak\n",
              s.result["ies_fac_per_candela"].get<double>(), compared, 100 * max_rel, 100 * max_of_peak);
  EXPECT_GT(compared, 1000);
  // The IES table every degree, interpolated by Cycles: the file's own interpolation error is (1°/φ0)²/4 =
  // 2·10⁻⁴ of the peak (docs/exports.md "IES"), 2·10⁻³ relative at 10 % of the peak; Cycles' interpolation and
  // its float angles add to it: 0.5 % relative, 0.5 % of the peak anywhere (the kink at φ0).
  EXPECT_LT(max_rel, 0.005);
  EXPECT_LT(max_of_peak, 0.005);
}

TEST(BlenderUnits, OneSampleOfAPointLightIsNoiseFree) {
  REQUIRE_SCENE();
  ASSERT_EQ(s.gltf_seed1.size(), s.gltf.size());
  double max_rel = 0;
  for (int r = 0; r < kPixels; ++r)
    for (int c = 0; c < kPixels; ++c) {
      const double a = s.gltf.at<double>(r, c), b = s.gltf_seed1.at<double>(r, c);
      if (a > 0) max_rel = std::max(max_rel, std::abs(a - b) / a);
    }
  std::printf("two seeds, 1 sample per pixel: max relative difference %.3g\n", max_rel);
  // A point light's shadow ray and a pixel-centre camera ray (filter width 0.01 px) are deterministic: the seed may
  // move only the sub-pixel position by ≤ 0.005 px, a relative change below 1e-4 on this floor's gradient.
  EXPECT_LT(max_rel, 1e-4);
}

}  // namespace
}  // namespace lightcap::render_check
