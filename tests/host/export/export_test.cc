// lightcap export on the simulated default studio (features level: calibrate, estimate with the true poses), checked
// by the tools artists' pipelines use: the Khronos glTF validator, tinygltf and three.js's GLTFLoader reading the file
// back, an IES parse-back and three.js's IESLoader, and the USD text's structure and numbers (docs/exports.md).
#include <gtest/gtest.h>

// As host/export/gltf_writer.cc, which holds tinygltf's implementation.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "common/io/calibration_file.h"
#include "common/io/text_file.h"
#include "host/export/export_frames.h"
#include "host/export/usd_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using lightcap::testing::CommandResult;
constexpr double kDeg = std::numbers::pi / 180.0;

CommandResult RunCli(const std::string& args) {
  return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

// One session per process: simulated, calibrated, its lights estimated with the true poses, exported twice
// (relative intensities into out/, candela from a lux reading into lux/).
struct ExportedSession {
  std::filesystem::path dir;
  nlohmann::json lights;      // out/lights.json
  nlohmann::json lux_lights;  // lux/lights.json
  ExportedSession() {
    dir = lightcap::testing::ScratchDir() / "session";
    const std::string scenario = (lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml").string();
    const std::string d = dir.string();
    for (const std::string& step :
         {"simulate " + scenario + " --out " + d, "calibrate " + d, "estimate " + d + " --truth-poses",
          "export " + d, "estimate " + d + " --truth-poses --lux 150@2.5:L00 --out " + d + "/lux/lights.json",
          "export " + d + " --lights " + d + "/lux/lights.json --out " + d + "/lux"}) {
      const CommandResult r = RunCli(step);
      EXPECT_EQ(r.exit_code, 0) << step << "\n" << r.out << r.err;
    }
    std::ifstream a(dir / "out" / "lights.json"), b(dir / "lux" / "lights.json");
    lights = nlohmann::json::parse(a);
    lux_lights = nlohmann::json::parse(b);
  }
};

const ExportedSession& Session() {
  static const ExportedSession s;
  return s;
}

Eigen::Vector3d Vec(const nlohmann::json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

// `node SCRIPT ARG` with the npm tools (scripts/npm-tools.sh); its one-line JSON output.
nlohmann::json RunNode(const std::string& script, const std::filesystem::path& arg) {
  const std::filesystem::path tools = LIGHTCAP_NPM_TOOLS;
  if (!std::filesystem::exists(tools / "node_modules")) {
    ADD_FAILURE() << tools << " has no node_modules: run scripts/npm-tools.sh (scripts/test.sh does)";
    return {};
  }
  const CommandResult r = lightcap::testing::RunCommand("LIGHTCAP_NPM_TOOLS=" + tools.string() + " node " +
                                                        std::string(LIGHTCAP_EXPORT_TEST_DIR) + "/" + script + " " +
                                                        arg.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
}

TEST(Export, BadInputIsOneLine) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  CommandResult r = RunCli("export " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: " + (dir / "out" / "lights.json").string() +
                       ": no lights (run lightcap estimate SESSION first)\n");
  r = RunCli("export " + Session().dir.string() + " --format gltf,fbx --out " + (dir / "x").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: --format: 'fbx' is not one of gltf, usd, ies, json\n");
}

// The Khronos validator: 0 errors, 0 warnings (infos: the probes are empty nodes, by design).
TEST(Export, GltfValidatorFindsNoErrorOrWarning) {
  for (const char* sub : {"out", "lux"}) {
    const nlohmann::json report = RunNode("validate_gltf.mjs", Session().dir / sub / "lights.gltf");
    ASSERT_FALSE(report.is_null());
    EXPECT_EQ(report["errors"], 0) << report.dump(1);
    EXPECT_EQ(report["warnings"], 0) << report.dump(1);
    std::printf("gltf-validator %s on %s: %d errors, %d warnings, %d infos\n",
                report["validator"].get<std::string>().c_str(), sub, report["errors"].get<int>(),
                report["warnings"].get<int>(), report["infos"].get<int>());
  }
}

// tinygltf reads the file back: every light's position, direction and intensity (k2, or candela with the lux
// reading) to 1e-6; the principal camera's position and viewing direction as calibration.yaml has them.
TEST(Export, GltfRoundTripGivesTheLightsAndThePrincipalCamera) {
  const Eigen::Matrix3d C = exporter::GltfFromWorld();
  for (const bool lux : {false, true}) {
    const std::filesystem::path file = Session().dir / (lux ? "lux" : "out") / "lights.gltf";
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &err, &warn, file.string())) << err;
    const nlohmann::json& lights = lux ? Session().lux_lights : Session().lights;
    ASSERT_EQ(model.lights.size(), lights["lights"].size());
    int found = 0;
    for (const tinygltf::Node& node : model.nodes) {
      const auto ext = node.extensions.find("KHR_lights_punctual");
      if (ext == node.extensions.end()) continue;
      const tinygltf::Light& light = model.lights.at(ext->second.Get("light").GetNumberAsInt());
      const nlohmann::json* l = nullptr;
      for (const nlohmann::json& x : lights["lights"])
        if (x["id"] == node.name) l = &x;
      ASSERT_NE(l, nullptr) << node.name;
      ++found;
      const Eigen::Vector3d p(node.translation[0], node.translation[1], node.translation[2]);
      const Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
      EXPECT_LT((C.transpose() * p - Vec((*l)["position_m"])).norm(), 1e-6) << node.name;
      EXPECT_LT((C.transpose() * (q * Eigen::Vector3d(0, 0, -1)) - Vec((*l)["direction"])).norm(), 1e-6);
      const double expected = lux ? (*l)["intensity_cd"].get<double>() : (*l)["k2"].get<double>();
      EXPECT_NEAR(light.intensity, expected, 1e-6 * expected) << node.name;
      EXPECT_EQ(light.type, "spot");
      EXPECT_LT(light.spot.innerConeAngle, light.spot.outerConeAngle);
      EXPECT_EQ(node.extras.Get("lightcap").Get("intensity_units").Get<std::string>(), lux ? "candela" : "relative");
    }
    EXPECT_EQ(found, static_cast<int>(lights["lights"].size()));
  }
  const MultiCameraCalibration cal = ReadCalibrationFile(Session().dir / "out" / "calibration.yaml");
  const CalibratedCamera* principal = cal.FindCamera("principal");
  ASSERT_NE(principal, nullptr);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &err, &warn, (Session().dir / "out" / "lights.gltf").string()));
  bool seen = false;
  for (const tinygltf::Node& node : model.nodes) {
    if (node.name != "principal" || node.camera < 0) continue;
    seen = true;
    const Eigen::Vector3d p(node.translation[0], node.translation[1], node.translation[2]);
    const Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    EXPECT_LT((C.transpose() * p - principal->T_world_cam.translation).norm(), 1e-6);
    const Eigen::Vector3d forward = principal->T_world_cam.rotation * Eigen::Vector3d::UnitZ();
    EXPECT_LT((C.transpose() * (q * Eigen::Vector3d(0, 0, -1)) - forward).norm(), 1e-6);
    const Eigen::Vector3d down = principal->T_world_cam.rotation * Eigen::Vector3d::UnitY();
    EXPECT_LT((C.transpose() * (q * Eigen::Vector3d(0, -1, 0)) - down).norm(), 1e-6);
    const double fy = principal->intrinsics.params[1];
    EXPECT_NEAR(model.cameras.at(node.camera).perspective.yfov, 2 * std::atan(principal->intrinsics.height / (2 * fy)),
                1e-9);
  }
  EXPECT_TRUE(seen);
}

struct IesFile {
  std::vector<double> numbers;  // everything after TILT=NONE
  std::vector<std::string> keywords;
};

IesFile ParseIes(const std::filesystem::path& path) {
  std::istringstream in(ReadTextFile(path));
  IesFile f;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "IESNA:LM-63-2002");
  while (std::getline(in, line) && line != "TILT=NONE") f.keywords.push_back(line);
  for (double v; in >> v;) f.numbers.push_back(v);
  return f;
}

// The IES file parsed back: Type C, the vertical angles 0..180 every degree plus the cut-off φ0, one horizontal
// angle, and the candela values I(φ) = k2·(1 − (φ/φ0)²) to the digits written (φ0 is written to 1e-4°); linear
// interpolation of the table is within 0.1 % of the peak of the exact model everywhere (the issue's bar; the
// quadratic's curvature over 1° gives ≈ (1°/φ0)²/4 ≈ 2e-4).
TEST(Export, IesParsesBackToTheQuadraticFalloff) {
  for (const bool lux : {false, true}) {
    const nlohmann::json& lights = lux ? Session().lux_lights : Session().lights;
    for (const nlohmann::json& l : lights["lights"]) {
      const IesFile f = ParseIes(Session().dir / (lux ? "lux" : "out") / "ies" / (l["id"].get<std::string>() + ".ies"));
      const std::size_t n = static_cast<std::size_t>(f.numbers.at(3));  // vertical angles: 0..180 and φ0
      ASSERT_EQ(n, 182u) << "every degree and the cut-off";
      ASSERT_EQ(f.numbers.size(), 10u + 3u + n + 1u + n);
      EXPECT_EQ(f.numbers[0], 1);    // lamps
      EXPECT_EQ(f.numbers[1], -1);   // absolute photometry
      EXPECT_EQ(f.numbers[4], 1);    // horizontal angles
      EXPECT_EQ(f.numbers[5], 1);    // Type C
      EXPECT_EQ(f.numbers[6], 2);    // metres
      const double peak = lux ? l["intensity_cd"].get<double>() : l["k2"].get<double>();
      const double cutoff = l["cutoff_half_angle_deg"].get<double>();
      const auto model = [&](double phi_deg) {
        return phi_deg < cutoff ? peak * (1 - (phi_deg / cutoff) * (phi_deg / cutoff)) : 0.0;
      };
      const double* angles = &f.numbers[13];
      const double* values = &f.numbers[13 + n + 1];
      EXPECT_EQ(angles[0], 0);
      EXPECT_EQ(angles[n - 1], 180);
      for (std::size_t k = 0; k < n; ++k) {
        if (k > 0) EXPECT_GT(angles[k], angles[k - 1]);
        EXPECT_NEAR(values[k], model(angles[k]), 1e-5 * peak + 2 * peak * 1e-4 / cutoff) << angles[k];
      }
      double worst = 0;
      for (double phi = 0.05; phi < 180; phi += 0.1) {
        std::size_t k = 0;
        while (angles[k + 1] < phi) ++k;
        const double interpolated =
            values[k] + (phi - angles[k]) / (angles[k + 1] - angles[k]) * (values[k + 1] - values[k]);
        worst = std::max(worst, std::abs(interpolated - model(phi)) / peak);
      }
      EXPECT_LT(worst, 1e-3) << l["id"];
      EXPECT_NE(std::find(f.keywords.begin(), f.keywords.end(),
                          std::string("[_LIGHTCAP_UNITS] ") + (lux ? "candela" : "relative")),
                f.keywords.end());
    }
  }
}

// three.js's IESLoader builds the profile a three.js viewer renders with: normalised to the peak, sampled at 180
// angles over 0..180°; it is 1 − (φ/φ0)² within 0.1 %.
TEST(Export, ThreeJsIesLoaderReadsTheProfile) {
  for (const nlohmann::json& l : Session().lights["lights"]) {
    const nlohmann::json r =
        RunNode("parse_ies_three.mjs", Session().dir / "out" / "ies" / (l["id"].get<std::string>() + ".ies"));
    ASSERT_FALSE(r.is_null());
    ASSERT_EQ(r["samples"].size(), 180u);
    const double cutoff = l["cutoff_half_angle_deg"].get<double>();
    double worst = 0;
    for (int k = 0; k < 180; ++k) {
      const double phi = k * 180.0 / 179.0;
      const double expected = phi < cutoff ? 1 - (phi / cutoff) * (phi / cutoff) : 0.0;
      worst = std::max(worst, std::abs(r["samples"][k].get<double>() - expected));
    }
    EXPECT_LT(worst, 1e-3) << l["id"];
  }
}

// three.js's GLTFLoader (what a three.js viewer builds from the file): one SpotLight per light at C·position, aimed
// along C·direction, with k2 as intensity, the fitted outer cone as its angle and penumbra 1 − inner/outer; every
// calibrated camera, the principal one with the vertical field of view of its fy.
TEST(Export, ThreeJsGltfLoaderBuildsTheSpotLightsAndCameras) {
  const nlohmann::json r = RunNode("parse_gltf_three.mjs", Session().dir / "out" / "lights.gltf");
  ASSERT_FALSE(r.is_null());
  const Eigen::Matrix3d C = exporter::GltfFromWorld();
  std::ifstream in(Session().dir / "out" / "lights_export.json");
  const nlohmann::json fits = nlohmann::json::parse(in);
  ASSERT_EQ(r["lights"].size(), Session().lights["lights"].size());
  for (const nlohmann::json& l : Session().lights["lights"]) {
    const nlohmann::json* three = nullptr;
    for (const nlohmann::json& x : r["lights"])
      if (x["name"] == l["id"]) three = &x;
    ASSERT_NE(three, nullptr) << l["id"];
    const nlohmann::json* fit = nullptr;
    for (const nlohmann::json& x : fits["lights"])
      if (x["id"] == l["id"]) fit = &x;
    ASSERT_NE(fit, nullptr);
    EXPECT_LT((Vec((*three)["position"]) - C * Vec(l["position_m"])).norm(), 1e-6) << l["id"];
    EXPECT_LT((Vec((*three)["direction"]) - C * Vec(l["direction"])).norm(), 1e-6) << l["id"];
    EXPECT_NEAR((*three)["intensity"].get<double>(), l["k2"].get<double>(), 1e-6 * l["k2"].get<double>());
    const double outer = (*fit)["outer_cone_deg"].get<double>() * kDeg, inner = (*fit)["inner_cone_deg"].get<double>() * kDeg;
    EXPECT_NEAR((*three)["angle"].get<double>(), outer, 1e-9) << l["id"];
    EXPECT_NEAR((*three)["penumbra"].get<double>(), 1 - inner / outer, 1e-9) << l["id"];
  }
  const MultiCameraCalibration cal = ReadCalibrationFile(Session().dir / "out" / "calibration.yaml");
  EXPECT_EQ(r["cameras"].size(), cal.cameras.size());
  for (const nlohmann::json& c : r["cameras"])
    if (c["name"] == "principal") {
      const CalibratedCamera* p = cal.FindCamera("principal");
      EXPECT_NEAR(c["fov"].get<double>(), 2 * std::atan(p->intrinsics.height / (2 * p->intrinsics.params[1])) / kDeg,
                  1e-6);
    }
}

// The USD text: balanced, Z up in metres, one SphereLight per light whose transform puts it at the position with
// its local −Z on the direction, intensity I/(π r²), both shaping variants, the IES file it names present.
TEST(Export, UsdaHoldsTheLightsAndTheCameras) {
  const std::filesystem::path file = Session().dir / "out" / "lights.usda";
  const std::string text = ReadTextFile(file);
  EXPECT_EQ(text.rfind("#usda 1.0\n", 0), 0u);
  EXPECT_NE(text.find("upAxis = \"Z\""), std::string::npos);
  EXPECT_NE(text.find("metersPerUnit = 1"), std::string::npos);
  EXPECT_EQ(std::count(text.begin(), text.end(), '{'), std::count(text.begin(), text.end(), '}'));
  EXPECT_EQ(std::count(text.begin(), text.end(), '('), std::count(text.begin(), text.end(), ')'));
  EXPECT_NE(text.find("def Camera \"principal\""), std::string::npos);
  const double r = exporter::kUsdLightRadiusM;
  for (const nlohmann::json& l : Session().lights["lights"]) {
    const std::string id = l["id"];
    const std::size_t at = text.find("def SphereLight \"" + id + "\"");
    ASSERT_NE(at, std::string::npos) << id;
    const std::string block = text.substr(at, text.find("def SphereLight", at + 1) - at);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(block, m, std::regex(R"(float inputs:intensity = ([-0-9.e+]+))")));
    EXPECT_NEAR(std::stod(m[1]), l["k2"].get<double>() / (std::numbers::pi * r * r), 1e-6 * std::stod(m[1]));
    const std::string num = R"(([-0-9.e+]+))";
    ASSERT_TRUE(std::regex_search(
        block, m,
        std::regex(R"(xformOp:transform = \( \()" + num + ", " + num + ", " + num + R"(, 0\), \()" + num + ", " + num +
                   ", " + num + R"(, 0\), \()" + num + ", " + num + ", " + num + R"(, 0\), \()" + num + ", " + num +
                   ", " + num + R"(, 1\) \))")));
    const Eigen::Vector3d z_row(std::stod(m[7]), std::stod(m[8]), std::stod(m[9]));
    const Eigen::Vector3d t_row(std::stod(m[10]), std::stod(m[11]), std::stod(m[12]));
    EXPECT_LT((z_row + Vec(l["direction"])).norm(), 1e-6) << id;
    EXPECT_LT((t_row - Vec(l["position_m"])).norm(), 1e-6) << id;
    EXPECT_NE(block.find("\"cone\" {"), std::string::npos);
    EXPECT_NE(block.find("asset inputs:shaping:ies:file = @./ies/" + id + ".ies@"), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(file.parent_path() / "ies" / (id + ".ies")));
  }
}

}  // namespace
}  // namespace lightcap
