// Tests of studio.yaml: the documented example, exact round trips, and the one-line errors of broken files.
#include "common/studio/studio_yaml.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

std::filesystem::path ExamplePath() { return testing::SourceDir() / "docs" / "examples" / "studio.yaml"; }

using testing::ErrorOf;

std::string ParseError(const std::string& text, const std::string& file = "s.yaml") {
  return ErrorOf([&] { ParseStudio(text, file); });
}

// Replaces the first occurrence of `from` in `text` (which must be there).
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The 1-based line of the first occurrence of `needle` in `text`.
int LineOfText(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Rotations go through a quaternion on the way out: R(q(R)) agrees with R to a few rounding errors of the
// ~30 flops per entry; 16 ε covers them with margin and is still 1e5 × tighter than any real change.
constexpr double kRotationRoundTrip = 16 * std::numeric_limits<double>::epsilon();

void ExpectSamePose(const Rigid3d& a, const Rigid3d& b, const std::string& what) {
  EXPECT_LE((a.rotation.toRotationMatrix() - b.rotation.toRotationMatrix()).cwiseAbs().maxCoeff(), kRotationRoundTrip)
      << what;
  EXPECT_EQ(a.translation, b.translation) << what;  // translations are written exactly
}

// Every field equal; doubles bit-identical except rotations (see above).
void ExpectSameStudio(const Studio& a, const Studio& b) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (std::size_t i = 0; i < a.cameras.size(); ++i) {
    const StudioCamera& x = a.cameras[i];
    const StudioCamera& y = b.cameras[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.role, y.role);
    EXPECT_EQ(CameraModelName(x.intrinsics.model), CameraModelName(y.intrinsics.model));
    EXPECT_EQ(x.intrinsics.width, y.intrinsics.width);
    EXPECT_EQ(x.intrinsics.height, y.intrinsics.height);
    EXPECT_EQ(x.intrinsics.params, y.intrinsics.params) << x.id;
    ASSERT_EQ(x.T_world_cam.has_value(), y.T_world_cam.has_value()) << x.id;
    if (x.T_world_cam) ExpectSamePose(*x.T_world_cam, *y.T_world_cam, x.id);
    EXPECT_EQ(x.unit_id, y.unit_id);
    EXPECT_EQ(x.curve_public_key, y.curve_public_key);
  }
  EXPECT_EQ(a.pattern.kind, b.pattern.kind);
  EXPECT_EQ(a.pattern.rows, b.pattern.rows);
  EXPECT_EQ(a.pattern.cols, b.pattern.cols);
  EXPECT_EQ(a.pattern.spacing_m, b.pattern.spacing_m);
  EXPECT_EQ(a.pattern.circle_diameter_m, b.pattern.circle_diameter_m);
  ASSERT_EQ(a.rig.has_value(), b.rig.has_value());
  if (a.rig) {
    ASSERT_EQ(a.rig->color_classes.size(), b.rig->color_classes.size());
    for (std::size_t i = 0; i < a.rig->color_classes.size(); ++i) {
      const MarkerColorClass& x = a.rig->color_classes[i];
      const MarkerColorClass& y = b.rig->color_classes[i];
      EXPECT_EQ(x.name, y.name);
      EXPECT_EQ(x.hue_min_rad, y.hue_min_rad) << x.name;  // radians survive the trip through degrees exactly
      EXPECT_EQ(x.hue_max_rad, y.hue_max_rad) << x.name;
      EXPECT_EQ(x.min_saturation, y.min_saturation);
      EXPECT_EQ(x.min_value, y.min_value);
      EXPECT_EQ(x.rgb_linear, y.rgb_linear);
    }
    ASSERT_EQ(a.rig->markers.size(), b.rig->markers.size());
    for (std::size_t i = 0; i < a.rig->markers.size(); ++i) {
      EXPECT_EQ(a.rig->markers[i].id, b.rig->markers[i].id);
      EXPECT_EQ(a.rig->markers[i].color_class, b.rig->markers[i].color_class);
      EXPECT_EQ(a.rig->markers[i].position_rig_m, b.rig->markers[i].position_rig_m);
      EXPECT_EQ(a.rig->markers[i].diameter_m, b.rig->markers[i].diameter_m);
    }
    ASSERT_EQ(a.rig->T_rig_cam.has_value(), b.rig->T_rig_cam.has_value());
    if (a.rig->T_rig_cam) ExpectSamePose(*a.rig->T_rig_cam, *b.rig->T_rig_cam, "T_rig_cam");
    ASSERT_EQ(a.rig->T_rig_cam_sigma.has_value(), b.rig->T_rig_cam_sigma.has_value());
    if (a.rig->T_rig_cam_sigma) {
      EXPECT_EQ(a.rig->T_rig_cam_sigma->rotation_rad, b.rig->T_rig_cam_sigma->rotation_rad);
      EXPECT_EQ(a.rig->T_rig_cam_sigma->translation_m, b.rig->T_rig_cam_sigma->translation_m);
    }
  }
  EXPECT_EQ(a.radiometric_alpha, b.radiometric_alpha);
}

TEST(StudioYamlTest, ExampleLoadsAsDocumented) {
  const Studio s = LoadStudio(ExamplePath());
  EXPECT_EQ(s.version, 1);
  EXPECT_EQ(s.name, "stage-a");
  ASSERT_EQ(s.cameras.size(), 8u);
  const std::vector<const StudioCamera*> witnesses = s.CamerasWithRole(CameraRole::kWitness);
  ASSERT_EQ(witnesses.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    const StudioCamera& w = *witnesses[static_cast<std::size_t>(i)];
    EXPECT_EQ(w.id, "w" + std::to_string(i));
    EXPECT_EQ(w.unit_id, "edge-w" + std::to_string(i));
    EXPECT_EQ(CameraModelName(w.intrinsics.model), "pinhole_brown_conrady");
    EXPECT_EQ(w.intrinsics.width, 1920);
    EXPECT_EQ(w.intrinsics.height, 1080);
  }
  EXPECT_EQ(s.FindCamera("w0")->curve_public_key, "Yne@$w-vo<fVvi]a<NY6T1ed:M$fCG*[IaLV{hID");
  EXPECT_EQ(s.FindCamera("w0")->intrinsics.params[0], 1402.5);
  EXPECT_FALSE(s.FindCamera("w5")->HasIntrinsicParams());
  EXPECT_FALSE(s.FindCamera("w5")->T_world_cam.has_value());
  // w0 is 2.6 m up on the 4 m circle, looking at (0, 0, 1): its optical axis (camera z in world) points there.
  const Rigid3d& T_world_w0 = *s.FindCamera("w0")->T_world_cam;
  const Eigen::Vector3d axis_world = T_world_w0.rotation.toRotationMatrix().col(2);
  const Eigen::Vector3d to_target = (Eigen::Vector3d(0, 0, 1) - T_world_w0.translation).normalized();
  // The example's quaternions and positions carry 9 and 3 decimals: the axis agrees to ~1e-3 rad.
  EXPECT_GT(axis_world.dot(to_target), std::cos(2e-3));

  const StudioCamera& principal = *s.CamerasWithRole(CameraRole::kPrincipal).at(0);
  EXPECT_EQ(principal.intrinsics.width, 4096);
  EXPECT_EQ(principal.intrinsics.height, 2160);
  EXPECT_EQ(principal.T_world_cam->translation, Eigen::Vector3d(0, -3.5, 1.6));
  const StudioCamera& probe = *s.CamerasWithRole(CameraRole::kProbe).at(0);
  EXPECT_EQ(CameraModelName(probe.intrinsics.model), "kannala_brandt");
  EXPECT_EQ(probe.intrinsics.width, 6000);
  EXPECT_EQ(probe.intrinsics.params.size(), 8u);

  EXPECT_EQ(s.pattern.kind, PatternKind::kAsymmetricCircles);
  EXPECT_EQ(s.pattern.PatternSize(), cv::Size(4, 11));
  EXPECT_EQ(s.pattern.spacing_m, 0.04);
  ASSERT_TRUE(s.rig.has_value());
  EXPECT_EQ(s.rig->color_classes.size(), 3u);
  EXPECT_EQ(s.rig->markers.size(), 6u);
  EXPECT_EQ(s.rig->color_classes[0].hue_min_rad, 340 * (std::numbers::pi / 180));
  ASSERT_TRUE(s.rig->T_rig_cam.has_value());
  EXPECT_EQ(s.rig->T_rig_cam->translation, Eigen::Vector3d(0, 0, -0.08));
  EXPECT_EQ(s.rig->T_rig_cam_sigma->translation_m, 0.002);
  EXPECT_EQ(s.radiometric_alpha, -0.12);
}

TEST(StudioYamlTest, ExampleRoundTripsThroughText) {
  const Studio original = LoadStudio(ExamplePath());
  const std::string text = StudioToYaml(original);
  EXPECT_EQ(text.find("format: lightcap.studio/1"), text.find('\n') + 1) << "format is the first key:\n" << text;
  const Studio again = ParseStudio(text, "round_trip.yaml");
  ExpectSameStudio(original, again);
  // Writing the re-read studio changes nothing but possibly the last bits of rotations.
  ExpectSameStudio(again, ParseStudio(StudioToYaml(again), "round_trip_2.yaml"));
}

TEST(StudioYamlTest, SaveThenLoadKeepsEveryDouble) {
  Studio studio = LoadStudio(ExamplePath());
  // Awkward values: no short decimal form, tiny, huge, negative zero.
  studio.cameras[0].intrinsics.params = {
      1400.0 + 1.0 / 3.0, 1e-300 + 1401, 960.1, 540.2, -1.0 / 7.0, 5e-324, -0.0, 1e-17, 2.0 / 3.0};
  studio.cameras[0].T_world_cam->translation = Eigen::Vector3d(std::numbers::pi, -std::numbers::e, 1.0 / 3.0);
  studio.rig->color_classes[1].hue_min_rad = 1.2345678901234567;
  studio.rig->T_rig_cam_sigma->rotation_rad = 0.1 * (std::numbers::pi / 180);
  studio.radiometric_alpha = -0.123456789012345678;
  const std::filesystem::path path = testing::ScratchDir() / "studio.yaml";
  SaveStudio(studio, path);
  const Studio loaded = LoadStudio(path);
  ExpectSameStudio(studio, loaded);
  EXPECT_TRUE(std::signbit(loaded.cameras[0].intrinsics.params[6]));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

TEST(StudioYamlTest, SaveRefusesAnInvalidStudio) {
  Studio studio = LoadStudio(ExamplePath());
  studio.cameras[3].id = "w0";
  const std::filesystem::path path = testing::ScratchDir() / "studio.yaml";
  EXPECT_EQ(ErrorOf([&] { SaveStudio(studio, path); }),
            path.string() + ": cameras[3].id: duplicate camera id 'w0' (also cameras[0]) (not saved)");
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(StudioYamlTest, TryLoadStudioReportsInsteadOfThrowing) {
  Studio studio;
  std::string why;
  EXPECT_FALSE(TryLoadStudio("/nonexistent/studio.yaml", &studio, &why));
  EXPECT_EQ(why, "/nonexistent/studio.yaml: cannot open file: No such file or directory");
  EXPECT_TRUE(studio.cameras.empty());
  EXPECT_TRUE(TryLoadStudio(ExamplePath(), &studio, &why));
  EXPECT_EQ(studio.cameras.size(), 8u);
}

// Every file in docs/examples/bad/ fails with exactly the message its first line announces.
TEST(StudioYamlTest, BrokenExamplesFailWithTheirDocumentedMessage) {
  const std::filesystem::path dir = testing::SourceDir() / "docs" / "examples" / "bad";
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string text = ReadTextFile(entry.path());
    const std::string tag = "# expect: ";
    ASSERT_EQ(text.rfind(tag, 0), 0u) << entry.path() << " must start with '" << tag << "'";
    const std::string expected = text.substr(tag.size(), text.find('\n') - tag.size());
    const std::string file = entry.path().filename().string();
    EXPECT_EQ(ParseError(text, file), expected) << entry.path();
    // The same through LoadStudio, whose file part is the path as given.
    const std::string loaded = ErrorOf([&] { LoadStudio(entry.path()); });
    EXPECT_EQ(loaded, entry.path().parent_path().string() + "/" + expected) << entry.path();
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

// Minimal valid studio for the targeted cases below (line numbers on the right).
constexpr const char* kMinimal =
    "format: lightcap.studio/1\n"                            // 1
    "cameras:\n"                                             // 2
    "  - id: w0\n"                                           // 3
    "    role: witness\n"                                    // 4
    "    intrinsics:\n"                                      // 5
    "      model: pinhole_brown_conrady\n"                   // 6
    "      image_width: 1920\n"                              // 7
    "      image_height: 1080\n"                             // 8
    "      params: [1400, 1400, 960, 540, 0, 0, 0, 0, 0]\n"  // 9
    "    T_world_cam:\n"                                     // 10
    "      rotation_wxyz: [0, 1, 0, 0]\n"                    // 11
    "      translation_m: [0, 0, 2.6]\n"                     // 12
    "pattern:\n"                                             // 13
    "  kind: chessboard\n"                                   // 14
    "  rows: 6\n"                                            // 15
    "  cols: 9\n"                                            // 16
    "  spacing_m: 0.025\n";                                  // 17

TEST(StudioYamlTest, MinimalStudioParses) {
  const Studio s = ParseStudio(kMinimal, "s.yaml");
  // The file's matrix diag(1, -1, -1) is exact in a quaternion (x = 1): it comes back bit-exact.
  EXPECT_EQ(s.cameras.at(0).T_world_cam->rotation.toRotationMatrix(),
            Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix());
  EXPECT_EQ(s.pattern.kind, PatternKind::kChessboard);
  EXPECT_FALSE(s.rig.has_value());
  EXPECT_FALSE(s.radiometric_alpha.has_value());
}

// OpenCV's rational model (CALIB_RATIONAL_MODEL) in a studio: 12 parameters in OpenCV's order, every double kept;
// the wrong count names the model's order.
TEST(StudioYamlTest, RationalModelRoundTrips) {
  Studio studio = LoadStudio(ExamplePath());
  studio.cameras[0].intrinsics.model = PinholeRational{};
  studio.cameras[0].intrinsics.params = {1141.5927861955456, 1133.5742039888255, 946.35670752300769,
                                         542.71617591406186, 3.7306133762539053, 1.3271256205263615,
                                         1.2618101492889992e-04, 1.1365401771707369e-04, 2.8137247176673551e-02,
                                         4.1334365431966820, 2.7203523804453975, 1.0 / 3.0};
  const std::filesystem::path path = testing::ScratchDir() / "studio.yaml";
  SaveStudio(studio, path);
  EXPECT_NE(ReadTextFile(path).find("model: pinhole_rational"), std::string::npos);
  const Studio loaded = LoadStudio(path);
  ExpectSameStudio(studio, loaded);
  EXPECT_EQ(CameraModelName(loaded.cameras[0].intrinsics.model), "pinhole_rational");
  const std::string m = Replace(kMinimal, "model: pinhole_brown_conrady", "model: pinhole_rational");
  EXPECT_EQ(ParseError(m), "s.yaml:9: cameras[0].intrinsics.params: expected 12 numbers (fx fy cx cy k1 k2 p1 p2 k3 "
                           "k4 k5 k6) for pinhole_rational, got 9");
  EXPECT_EQ(ParseStudio(Replace(m, "0, 0, 0, 0, 0]", "0, 0, 0, 0, 0, 0.5, 0, 0]"), "s.yaml")
                .cameras[0]
                .intrinsics.params.size(),
            12u);
}

TEST(StudioYamlTest, ErrorsNameTheFieldAndItsLine) {
  const std::string m = kMinimal;
  EXPECT_EQ(ParseError(Replace(m, "role: witness", "role: wittness")),
            "s.yaml:4: cameras[0].role: unknown camera role 'wittness' (allowed: witness, principal, probe)");
  EXPECT_EQ(ParseError(Replace(m, "0, 0, 0, 0, 0]", "0, 0, 0, 0]")),
            "s.yaml:9: cameras[0].intrinsics.params: expected 9 numbers (fx fy cx cy k1 k2 p1 p2 k3) for "
            "pinhole_brown_conrady, got 8");
  EXPECT_EQ(ParseError(Replace(m, "[1400, 1400,", "[-1400, 1400,")),
            "s.yaml:9: cameras[0].intrinsics.params: fx and fy must be > 0 px, got -1400 and 1400");
  EXPECT_EQ(ParseError(Replace(m, "[0, 1, 0, 0]", "[0, 0.5, 0, 0]")),
            "s.yaml:11: cameras[0].T_world_cam.rotation_wxyz: quaternion norm 0.5 is not 1 (within 1e-3); the "
            "order is w x y z");
  EXPECT_EQ(ParseError(Replace(m, "      translation_m: [0, 0, 2.6]\n", "")),
            "s.yaml:10: cameras[0].T_world_cam.translation_m: missing required field 'translation_m'");
  EXPECT_EQ(
      ParseError(Replace(m, "rotation_wxyz: [0, 1, 0, 0]", "matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]")),
      "s.yaml:12: cameras[0].T_world_cam.translation_m: not used with matrix (the matrix holds the translation)");
  EXPECT_EQ(ParseError(Replace(m, "  spacing_m: 0.025\n", "  spacing_m: 0.025\n  circle_diameter_m: 0.01\n")),
            "s.yaml:18: pattern.circle_diameter_m: only for kind asymmetric_circles");
  EXPECT_EQ(ParseError(Replace(m, "spacing_m: 0.025", "spacing_m: -0.025")),
            "s.yaml:17: pattern.spacing_m: must be > 0 m, got -0.025");
  EXPECT_EQ(ParseError(Replace(m, "rows: 6", "rows: 1")), "s.yaml:15: pattern.rows: must be in [2, 1000], got 1");
  EXPECT_EQ(ParseError(Replace(m, "image_height: 1080", "image_height: 0")),
            "s.yaml:8: cameras[0].intrinsics.image_height: must be in [1, 100000] px, got 0");
  EXPECT_EQ(ParseError(Replace(m, "pattern:\n  kind", "patern:\n  kind")),
            "s.yaml:13: patern: unknown field 'patern' (did you mean 'pattern'? known: format, name, cameras, "
            "pattern, rig, radiometric_alpha)");
  EXPECT_EQ(ParseError(Replace(m, "  - id: w0\n", "  - id: w0\n    unit_id: edge w0\n")),
            "s.yaml:4: cameras[0].unit_id: 'edge w0' has the character ' ' (allowed: letters, digits, _ - .)");
  EXPECT_EQ(ParseError(Replace(m, "  - id: w0\n", "  - id: w0\n    unit_id: u0\n    curve_public_key: \"abc\"\n")),
            "s.yaml:5: cameras[0].curve_public_key: expected 40 characters of Z85, got 3 characters");
  EXPECT_EQ(ParseError(Replace(m, "format: lightcap.studio/1\n", "format: lightcap.calibration/1\n")),
            "s.yaml:1: format: expected 'lightcap.studio/1', got 'lightcap.calibration/1' (not a studio description)");
  EXPECT_EQ(ParseError(Replace(m, "format: lightcap.studio/1\n", "")),
            "s.yaml:1: format: missing required field 'format'");
  EXPECT_EQ(ParseError(m + "radiometric_alpha: -0.1\n"),
            "s.yaml:18: radiometric_alpha: describes the probe lens, but no camera has role 'probe'");
  EXPECT_EQ(ParseError(m + "cameras: []\n"), "s.yaml:18: cameras: field 'cameras' given twice (first at line 2)");
  EXPECT_EQ(ParseError("- just\n- a list\n"),
            "s.yaml:1: expected a studio description (a map starting with format: lightcap.studio/1)");
}

TEST(StudioYamlTest, ProbeCameraMustNotHaveAFixedPose) {
  const std::string text =
      Replace(Replace(kMinimal, "role: witness", "role: probe"), "pinhole_brown_conrady", "kannala_brandt");
  EXPECT_EQ(ParseError(Replace(text, "0, 0, 0, 0, 0]", "0, 0, 0, 0]")),
            "s.yaml:10: cameras[0].T_world_cam: the probe camera moves: its pose comes from the rig (rig.T_rig_cam)");
}

TEST(StudioYamlTest, ExampleWithOneMistakeReportsTheLineInTheExample) {
  const std::string example = ReadTextFile(ExamplePath());
  // A second principal camera: reported at its role line.
  const std::string two_principals =
      Replace(example, "  - id: probe\n    role: probe", "  - id: probe\n    role: principal");
  EXPECT_EQ(
      ParseError(two_principals, "studio.yaml"),
      "studio.yaml:" +
          std::to_string(LineOfText(two_principals, "    role: principal\n    intrinsics:\n      model: kannala")) +
          ": cameras[7].role: a second principal camera (first: 'principal'); a studio has at most one");
  // Overlapping hue ranges.
  const std::string overlap = Replace(example, "hue_deg: [90, 150]", "hue_deg: [10, 150]");
  EXPECT_EQ(ParseError(overlap, "studio.yaml"),
            "studio.yaml:" + std::to_string(LineOfText(overlap, "{name: green")) +
                ": rig.color_classes[1].hue_deg: [10, 150) overlaps colour class 'red' [340, 20)");
}

}  // namespace
}  // namespace lightcap
