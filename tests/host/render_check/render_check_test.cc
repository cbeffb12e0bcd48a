// lightcap render-check on the simulated default studio, the whole pipeline as processes (simulate → calibrate →
// handeye → register → estimate → export → render-check): Blender's glTF importer yields every exported light,
// the floor and the grey ball rendered with the estimated lights match the truth lamps rendered the same way, and
// the rendered floor illuminance matches lightcap's own model. Skips, visibly, where Blender is not installed.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "common/io/text_file.h"
#include "host/render_check/render_check.h"
#include "tests/host/render_check/blender_testing.h"
#include "tests/testing/test_support.h"

namespace lightcap::render_check {
namespace {

namespace fs = std::filesystem;
using lightcap::testing::CommandResult;
using nlohmann::json;

CommandResult RunCli(const std::string& args) {
  return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

struct CheckedSession {
  fs::path dir;
  CommandResult timeout, check, reseeded, report;
  double check_seconds = 0;
  json summary;
  cv::Mat floor_seed0, floor_seed1, view_seed0, view_seed1;  // the estimated glTF renders of two seeds
};

std::string Tail(const std::string& s) { return s.substr(s.size() > 3000 ? s.size() - 3000 : 0); }

const CheckedSession& Session() {
  static const CheckedSession s = [] {
    CheckedSession c;
    c.dir = lightcap::testing::ScratchDir() / "session";
    const std::string scenario = (lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml").string();
    const std::string d = c.dir.string();
    for (const std::string& step : {"simulate " + scenario + " --out " + d, "calibrate " + d, "handeye " + d,
                                    "register " + d, "estimate " + d, "export " + d}) {
      const CommandResult r = RunCli(step);
      EXPECT_EQ(r.exit_code, 0) << step << "\n" << r.out << r.err;
    }
    c.timeout = RunCli("render-check " + d + " --timeout 1");
    const auto start = std::chrono::steady_clock::now();
    c.check = RunCli("render-check " + d);
    c.check_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const fs::path out = c.dir / "out" / kRenderCheckDir;
    if (c.check.exit_code != 0 || !fs::exists(out / kRenderCheckFile)) return c;
    c.summary = json::parse(ReadTextFile(out / kRenderCheckFile));
    c.report = RunCli("report " + d);
    c.floor_seed0 = ReadExr(out / "estimated_gltf_floor_L00.exr");
    c.view_seed0 = ReadExr(out / "estimated_gltf_principal_L00.exr");
    const fs::path reseeded = c.dir / "reseeded";
    c.reseeded = RunCli("render-check " + d + " --paths gltf --no-truth --seed 7 --out " + reseeded.string());
    if (c.reseeded.exit_code == 0) {
      c.floor_seed1 = ReadExr(reseeded / "estimated_gltf_floor_L00.exr");
      c.view_seed1 = ReadExr(reseeded / "estimated_gltf_principal_L00.exr");
    }
    return c;
  }();
  return s;
}

TEST(RenderCheck, MissingBlenderOrExportIsOneLine) {
  const fs::path dir = lightcap::testing::ScratchDir();
  // Blender missing: checked first, the line says how to install it.
  CommandResult r = RunCli("render-check " + dir.string() + " --blender /nonexistent/blender");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: /nonexistent/blender: no such executable (install it: apt-get install "
                   "--no-install-recommends blender python3-numpy; or pass --blender PATH)\n");
  r = lightcap::testing::RunCommand("PATH=/nonexistent " + std::string(LIGHTCAP_CLI_PATH) + " render-check " +
                                    dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("lightcap: blender: not found on PATH (install it: apt-get install"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  LIGHTCAP_REQUIRE_BLENDER();
  // No lights: the session's own problem, as lightcap report says it.
  r = RunCli("render-check " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: " + (dir / "out" / "lights.json").string() +
                       ": no lights (run lightcap estimate SESSION first)\n");
}

void ExpectTimeoutIsOneLine(const CheckedSession& s) {
  EXPECT_EQ(s.timeout.exit_code, 1) << s.timeout.err;
  EXPECT_NE(s.timeout.err.find("Blender did not finish within 1 s (--timeout"), std::string::npos) << s.timeout.err;
  EXPECT_EQ(std::count(s.timeout.err.begin(), s.timeout.err.end(), '\n'), 1) << s.timeout.err;
}

void ExpectBlendersGltfImporterYieldsEveryExportedLight(const CheckedSession& s) {
  std::printf("%s", s.check.out.c_str());
  std::printf("render-check took %.1f s (Blender %.1f s, %d renders)\n", s.check_seconds,
              s.summary["blender_seconds"].get<double>(), s.summary["renders"].get<int>());
  const json& lights = s.summary["lights"];
  const json exported = json::parse(ReadTextFile(s.dir / "out" / "lights_export.json"));
  ASSERT_EQ(lights.size(), 4u);
  EXPECT_EQ(lights.size(), exported["lights"].size());
  for (const json& l : lights) {
    SCOPED_TRACE(l["id"].get<std::string>());
    EXPECT_TRUE(l["found"].get<bool>());
    EXPECT_LT(l["position_error_m"].get<double>(), 1e-3);
    EXPECT_LT(l["direction_error_deg"].get<double>(), 0.1);
    EXPECT_LT(l["outer_cone_error_deg"].get<double>(), 0.1);
    EXPECT_LT(l["inner_cone_error_deg"].get<double>(), 0.1);
    EXPECT_NEAR(l["energy_w"].get<double>() / l["expected_energy_w"].get<double>(), 1.0, 1e-6);
  }
}

// The renders are deterministic (measured: two seeds); the bounds below then hold the estimate's own error only.
void ExpectSamplingNoiseIsMeasuredWithTwoSeeds(const CheckedSession& s) {
  ASSERT_EQ(s.reseeded.exit_code, 0) << Tail(s.reseeded.err);
  for (const auto& [a, b, name] : {std::tuple{&s.floor_seed0, &s.floor_seed1, "floor"},
                                   std::tuple{&s.view_seed0, &s.view_seed1, "principal view"}}) {
    ASSERT_EQ(a->size(), b->size());
    double peak = 0, max_diff = 0;
    cv::minMaxLoc(*a, nullptr, &peak);
    cv::Mat diff;
    cv::absdiff(*a, *b, diff);
    cv::minMaxLoc(diff, nullptr, &max_diff);
    std::printf("%s, light L00, seeds 0 and 7 at 1 sample per pixel: max |difference| %.3g of the peak\n", name,
                max_diff / peak);
    // Noise-free: a point light's shadow rays, pixel-centre camera rays and a sharp mirror are deterministic.
    EXPECT_LT(max_diff / peak, 1e-4) << name;
  }
}

void ExpectEstimatedLightsRenderTheFloorAndGreyBallOfTheTruthLamps(const CheckedSession& s) {
  ASSERT_TRUE(s.summary["has_truth"].get<bool>());
  for (const std::string path : {"gltf", "ies"}) {
    SCOPED_TRACE(path);
    const json& p = s.summary["paths"][path];
    ASSERT_TRUE(p["floor_vs_truth"].is_object());
    std::printf("%s: floor vs truth RMS %.3f %% (max %.2f %%) over %d px; grey ball RMS %.3f %% over %d px; chrome "
                "ball RMS %.3f %% over %d px\n",
                path.c_str(), 100 * p["floor_vs_truth"]["rms_relative"].get<double>(),
                100 * p["floor_vs_truth"]["max_abs_relative"].get<double>(), p["floor_vs_truth"]["pixels"].get<int>(),
                100 * p["grey_ball_vs_truth"]["rms_relative"].get<double>(), p["grey_ball_vs_truth"]["pixels"].get<int>(),
                100 * p["chrome_ball_vs_truth"]["rms_relative"].get<double>(),
                p["chrome_ball_vs_truth"]["pixels"].get<int>());
    // The sampling noise is < 1e-4 (above), so the differences are the estimate's: k2 within 0.2 %, positions
    // within 0.5 mm (docs/lights.md) give 0.44 % RMS on lightcap's own map (docs/report.md); the acceptance's 1 %.
    EXPECT_GT(p["floor_vs_truth"]["pixels"].get<int>(), 10000);
    EXPECT_LT(p["floor_vs_truth"]["rms_relative"].get<double>(), 0.01);
    EXPECT_GT(p["grey_ball_vs_truth"]["pixels"].get<int>(), 200);
    EXPECT_LT(p["grey_ball_vs_truth"]["rms_relative"].get<double>(), 0.01);
    // The chrome ball mirrors the lit floor in its lower half and the black studio above: compared where the truth
    // is ≥ 5 % of its peak, at least a quarter of the disc (measured: 161 of 372 px).
    EXPECT_GT(4 * p["chrome_ball_vs_truth"]["pixels"].get<int>(), p["grey_ball_vs_truth"]["pixels"].get<int>());
  }
}

void ExpectRenderedFloorIlluminanceMatchesLightcapsModel(const CheckedSession& s) {
  for (const auto& [path, model] : {std::pair{"ies", "quadratic"}, std::pair{"gltf", "blender_spot"}}) {
    SCOPED_TRACE(path);
    const json& pc = s.summary["paths"][path]["floor_vs_model"];
    EXPECT_EQ(pc["model"], model);
    std::printf("%s: %d floor points vs lightcap's %s model: RMS %.3f %%, max %.3f %%\n", path,
                pc["points"].get<int>(), model, 100 * pc["rms_relative"].get<double>(),
                100 * pc["max_abs_relative"].get<double>());
    EXPECT_GE(pc["points"].get<int>(), 20);
    EXPECT_LT(pc["max_abs_relative"].get<double>(), 0.03);
  }
  const json& q = s.summary["paths"]["gltf"]["floor_vs_quadratic"];
  std::printf("gltf vs the quadratic fall-off (the cone approximation as Blender renders it): RMS %.2f %%, max %.2f %%\n",
              100 * q["rms_relative"].get<double>(), 100 * q["max_abs_relative"].get<double>());
}

void ExpectUsdIsNotRenderedAndTheSummarySaysWhy(const CheckedSession& s) {
  // Debian's Blender 3.4.1 is built without USD (measured: bpy.app.build_options.usd is False and
  // bpy.ops.wm.usd_import is not registered), so lights.usda cannot be imported by it at all.
  if (s.summary["usd_available"].get<bool>()) {
    ADD_FAILURE() << "this Blender has USD: extend the check to lights.usda";
    return;
  }
  EXPECT_NE(s.summary["usd_note"].get<std::string>().find("built without USD"), std::string::npos);
  EXPECT_NE(s.check.out.find("usd: Blender"), std::string::npos) << s.check.out;
}

void ExpectWritesRendersAndDifferenceImages(const CheckedSession& s) {
  const fs::path out = s.dir / "out" / kRenderCheckDir;
  for (const char* f : {"estimated_gltf_floor.png", "truth_gltf_floor.png", "difference_gltf_floor.png",
                        "estimated_ies_principal.png", "difference_ies_principal.png", "blender.log", "job.json"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
}

// lightcap report shows the check: its section with the import figures and the renders' images.
void ExpectReportHasTheRenderCheckSection(const CheckedSession& s) {
  ASSERT_EQ(s.report.exit_code, 0) << s.report.out << s.report.err;
  const std::string html = ReadTextFile(s.dir / "out" / "report.html");
  EXPECT_NE(html.find("<h2 id=\"render-check\">"), std::string::npos);
  EXPECT_NE(html.find("imported 4 of 4 exported lights"), std::string::npos);
  EXPECT_EQ(html.find("No out/render_check/render_check.json"), std::string::npos);
  for (const char* id : {"plot-render-check-estimated_gltf_principal", "plot-render-check-difference_gltf_floor",
                         "plot-render-check-difference_ies_floor"})
    EXPECT_NE(html.find(id), std::string::npos) << id;
}

// One ctest case for the whole session (every TEST is a process of its own, and the pipeline and three Blender runs
// take ≈ 40 s): each part below reports its own failures.
TEST(RenderCheck, DefaultSimulatedStudio) {
  LIGHTCAP_REQUIRE_BLENDER();
  const CheckedSession& s = Session();
  ASSERT_EQ(s.check.exit_code, 0) << s.check.out << Tail(s.check.err);
  ASSERT_TRUE(s.summary.is_object());
  {
    SCOPED_TRACE("TimeoutIsOneLine");
    ExpectTimeoutIsOneLine(s);
  }
  {
    SCOPED_TRACE("BlendersGltfImporterYieldsEveryExportedLight");
    ExpectBlendersGltfImporterYieldsEveryExportedLight(s);
  }
  {
    SCOPED_TRACE("SamplingNoiseIsMeasuredWithTwoSeeds");
    ExpectSamplingNoiseIsMeasuredWithTwoSeeds(s);
  }
  {
    SCOPED_TRACE("EstimatedLightsRenderTheFloorAndGreyBallOfTheTruthLamps");
    ExpectEstimatedLightsRenderTheFloorAndGreyBallOfTheTruthLamps(s);
  }
  {
    SCOPED_TRACE("RenderedFloorIlluminanceMatchesLightcapsModel");
    ExpectRenderedFloorIlluminanceMatchesLightcapsModel(s);
  }
  {
    SCOPED_TRACE("UsdIsNotRenderedAndTheSummarySaysWhy");
    ExpectUsdIsNotRenderedAndTheSummarySaysWhy(s);
  }
  {
    SCOPED_TRACE("WritesRendersAndDifferenceImages");
    ExpectWritesRendersAndDifferenceImages(s);
  }
  {
    SCOPED_TRACE("ReportHasTheRenderCheckSection");
    ExpectReportHasTheRenderCheckSection(s);
  }
}

}  // namespace
}  // namespace lightcap::render_check
