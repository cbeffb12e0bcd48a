// Tests of the studio types: pattern geometry against OpenCV's convention and real detections, colour classes,
// lookups and the validity rules of FindStudioProblem.
#include "common/studio/studio.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>

#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// A valid studio with one witness, a probe and a rig of three markers.
Studio SmallStudio() {
  Studio s;
  StudioCamera w;
  w.id = "w0";
  w.role = CameraRole::kWitness;
  w.intrinsics = {PinholeBrownConrady{}, 1920, 1080, {1400, 1400, 960, 540, 0, 0, 0, 0, 0}};
  w.T_world_cam = Rigid3d::Identity();
  w.unit_id = "edge-w0";
  StudioCamera p;
  p.id = "probe";
  p.role = CameraRole::kProbe;
  p.intrinsics = {KannalaBrandt{}, 6000, 4000, {}};
  s.cameras = {w, p};
  s.pattern = {PatternKind::kAsymmetricCircles, 11, 4, 0.04, 0.03};
  Rig rig;
  rig.color_classes = {{"red", 340 * kDeg, 20 * kDeg, 0.5, 0.25, std::nullopt},
                       {"green", 90 * kDeg, 150 * kDeg, 0.5, 0.25, Eigen::Vector3d(0.1, 0.6, 0.1)}};
  rig.markers = {{"r0", "red", {0.2, 0, 0.05}, 0.04},
                 {"g0", "green", {-0.1, 0.17, 0}, 0.04},
                 {"r1", "red", {-0.1, -0.17, 0.1}, 0.04}};
  s.rig = rig;
  return s;
}

std::string ProblemOf(const Studio& s) {
  const std::optional<StudioProblem> p = FindStudioProblem(s);
  return p ? p->field + ": " + p->problem : "valid";
}

TEST(CalibrationPatternTest, AsymmetricGridMatchesOpenCvSampleFormula) {
  const CalibrationPattern p{PatternKind::kAsymmetricCircles, 11, 4, 0.04, 0.03};
  const std::vector<Eigen::Vector3d> pts = p.ObjectPoints();
  ASSERT_EQ(pts.size(), 44u);
  EXPECT_EQ(p.NumPoints(), 44);
  EXPECT_EQ(p.PatternSize(), cv::Size(4, 11));
  // OpenCV samples/cpp/calibration.cpp: Point3f((2*j + i % 2)*squareSize, i*squareSize, 0), row-major.
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d& q = pts[static_cast<std::size_t>(i * 4 + j)];
      EXPECT_EQ(q, Eigen::Vector3d((2 * j + i % 2) * 0.04, i * 0.04, 0.0)) << i << "," << j;
    }
  }
  // Nearest neighbours are diagonal, √2·spacing apart.
  EXPECT_DOUBLE_EQ((pts[0] - pts[4]).norm(), std::sqrt(2.0) * 0.04);
}

TEST(CalibrationPatternTest, ChessboardCornersAreASquareGrid) {
  const CalibrationPattern p{PatternKind::kChessboard, 6, 9, 0.025, 0.0};
  const std::vector<Eigen::Vector3d> pts = p.ObjectPoints();
  ASSERT_EQ(pts.size(), 54u);
  EXPECT_EQ(pts[10], Eigen::Vector3d(1 * 0.025, 1 * 0.025, 0));
  EXPECT_EQ(pts[53], Eigen::Vector3d(8 * 0.025, 5 * 0.025, 0));
}

// Homography (DLT, Hartley-normalised) mapping the pattern plane (x, y) to pixels; max residual in pixels.
double MaxHomographyResidual(const std::vector<Eigen::Vector3d>& p_pattern, const std::vector<Eigen::Vector2d>& uv) {
  const auto normaliser = [](const std::vector<Eigen::Vector2d>& v) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double d = 0;
    for (const auto& x : v) d += (x - mean).norm();
    const double s = std::sqrt(2.0) * static_cast<double>(v.size()) / d;
    Eigen::Matrix3d t;
    t << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
    return t;
  };
  std::vector<Eigen::Vector2d> xy;
  for (const auto& p : p_pattern) xy.emplace_back(p.x(), p.y());
  const Eigen::Matrix3d ta = normaliser(xy), tb = normaliser(uv);
  Eigen::MatrixXd a(2 * xy.size(), 9);
  for (std::size_t i = 0; i < xy.size(); ++i) {
    const Eigen::Vector3d x = ta * xy[i].homogeneous();
    const Eigen::Vector3d u = tb * uv[i].homogeneous();
    const auto r = static_cast<Eigen::Index>(2 * i);
    a.row(r) << 0, 0, 0, -x.transpose(), u.y() * x.transpose();
    a.row(r + 1) << x.transpose(), 0, 0, 0, -u.x() * x.transpose();
  }
  const Eigen::VectorXd h = Eigen::JacobiSVD<Eigen::MatrixXd>(a, Eigen::ComputeFullV).matrixV().col(8);
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const Eigen::Matrix3d hm = tb.inverse() * hn * ta;
  double worst = 0;
  for (std::size_t i = 0; i < xy.size(); ++i)
    worst = std::max(worst, ((hm * xy[i].homogeneous()).hnormalized() - uv[i]).norm());
  return worst;
}

// OpenCV's own detections of real asymmetric grids (opencv_extra test data) are ordered like ObjectPoints():
// a homography from our object points explains them up to lens distortion. A wrong order moves a point onto
// a neighbour's place, i.e. by at least the nearest-neighbour distance, so the bound is a quarter of it.
TEST(CalibrationPatternTest, OrderMatchesOpenCvDetectionsOfRealImages) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_acircles_640x480");
  const std::pair<int, cv::Size> cases[] = {{1, {7, 13}}, {4, {5, 5}}, {7, {3, 9}}};
  for (const auto& [index, size] : cases) {
    const std::string name = "acircles_corners" + std::to_string(index) + ".dat";
    cv::FileStorage fs((dir / name).string(), cv::FileStorage::READ);
    ASSERT_TRUE(fs.isOpened()) << name;
    cv::Mat corners;
    fs["corners"] >> corners;
    ASSERT_EQ(corners.total(), static_cast<std::size_t>(size.area())) << name;
    std::vector<Eigen::Vector2d> uv;
    for (std::size_t i = 0; i < corners.total(); ++i) {
      const cv::Vec2f c = corners.at<cv::Vec2f>(static_cast<int>(i));
      uv.emplace_back(c[0], c[1]);
    }
    const CalibrationPattern p{PatternKind::kAsymmetricCircles, size.height, size.width, 1.0, 0.5};
    double nearest = 1e9;
    for (std::size_t i = 0; i < uv.size(); ++i) {
      for (std::size_t j = i + 1; j < uv.size(); ++j) nearest = std::min(nearest, (uv[i] - uv[j]).norm());
    }
    EXPECT_LT(MaxHomographyResidual(p.ObjectPoints(), uv), 0.25 * nearest) << name;
  }
}

TEST(MarkerColorClassTest, HueRangeWrapsThroughZeroAndIsHalfOpen) {
  const MarkerColorClass red{"red", 340 * kDeg, 20 * kDeg, 0.5, 0.25, std::nullopt};
  EXPECT_TRUE(red.HueInRange(350 * kDeg));
  EXPECT_TRUE(red.HueInRange(0.0));
  EXPECT_TRUE(red.HueInRange(-5 * kDeg));  // taken modulo 2π
  EXPECT_TRUE(red.HueInRange(365 * kDeg));
  EXPECT_TRUE(red.HueInRange(340 * kDeg));  // min included
  EXPECT_FALSE(red.HueInRange(20 * kDeg));  // max excluded
  EXPECT_FALSE(red.HueInRange(180 * kDeg));
  EXPECT_TRUE(red.Contains(0.1, 0.5, 0.25));
  EXPECT_FALSE(red.Contains(0.1, 0.49, 0.9));
  EXPECT_FALSE(red.Contains(0.1, 0.9, 0.2));
  const MarkerColorClass green{"green", 90 * kDeg, 150 * kDeg, 0.5, 0.25, std::nullopt};
  EXPECT_TRUE(green.HueInRange(120 * kDeg));
  EXPECT_FALSE(green.HueInRange(10 * kDeg));
}

TEST(StudioTest, NamesRoundTrip) {
  for (CameraRole r : {CameraRole::kWitness, CameraRole::kPrincipal, CameraRole::kProbe}) {
    EXPECT_EQ(CameraRoleFromName(CameraRoleName(r)), r);
  }
  EXPECT_FALSE(CameraRoleFromName("Witness").has_value());
  EXPECT_EQ(PatternKindFromName(PatternKindName(PatternKind::kChessboard)), PatternKind::kChessboard);
  EXPECT_EQ(PatternKindFromName("asymmetric_circles"), PatternKind::kAsymmetricCircles);
  EXPECT_EQ(CameraParamOrder(KannalaBrandt{}), "fx fy cx cy k1 k2 k3 k4");
}

TEST(StudioTest, LookupsByIdAndRole) {
  const Studio s = SmallStudio();
  ASSERT_NE(s.FindCamera("probe"), nullptr);
  EXPECT_EQ(s.FindCamera("probe")->role, CameraRole::kProbe);
  EXPECT_EQ(s.FindCamera("nope"), nullptr);
  EXPECT_EQ(s.CamerasWithRole(CameraRole::kWitness).size(), 1u);
  EXPECT_TRUE(s.CamerasWithRole(CameraRole::kPrincipal).empty());
  EXPECT_FALSE(s.cameras[1].HasIntrinsicParams());
  EXPECT_EQ(s.rig->FindColorClass("green")->min_saturation, 0.5);
  EXPECT_EQ(s.rig->FindColorClass("blue"), nullptr);
}

TEST(StudioTest, SmallStudioIsValid) { EXPECT_EQ(ProblemOf(SmallStudio()), "valid"); }

TEST(StudioTest, EachRuleNamesItsField) {
  Studio s = SmallStudio();
  s.cameras[1].id = "w0";
  EXPECT_EQ(ProblemOf(s), "cameras[1].id: duplicate camera id 'w0' (also cameras[0])");

  s = SmallStudio();
  s.cameras.push_back(s.cameras[1]);
  s.cameras[2].id = "probe2";
  EXPECT_EQ(ProblemOf(s), "cameras[2].role: a second probe camera (first: 'probe'); a studio has at most one");

  s = SmallStudio();
  s.cameras[1].role = CameraRole::kWitness;
  EXPECT_EQ(ProblemOf(s), "rig: a rig carries the probe camera, but no camera has role 'probe'");

  s = SmallStudio();
  s.cameras[1].unit_id = "edge-p";
  EXPECT_EQ(ProblemOf(s), "cameras[1].unit_id: only witness and principal cameras are streamed by an edge unit");

  s = SmallStudio();
  s.cameras[0].intrinsics.params.pop_back();
  EXPECT_EQ(ProblemOf(s), "cameras[0].intrinsics.params: expected 9 parameters (fx fy cx cy k1 k2 p1 p2 k3), got 8");

  s = SmallStudio();
  s.cameras[0].intrinsics.params[4] = std::nan("");
  EXPECT_EQ(ProblemOf(s), "cameras[0].intrinsics.params: parameters must be finite");

  s = SmallStudio();
  s.cameras[0].T_world_cam->rotation.coeffs() *= 1.001;  // breaks the unit-quaternion invariant
  EXPECT_EQ(ProblemOf(s).rfind("cameras[0].T_world_cam: the rotation quaternion is not unit", 0), 0u) << ProblemOf(s);

  s = SmallStudio();
  s.cameras[0].curve_public_key = "Yne@$w-vo<fVvi]a<NY6T1ed:M$fCG*[IaLV{hI\"";  // '"' is not Z85
  EXPECT_EQ(ProblemOf(s), "cameras[0].curve_public_key: expected 40 characters of Z85, got 40 characters outside Z85");

  s = SmallStudio();
  s.pattern.circle_diameter_m = 0.0;
  EXPECT_EQ(ProblemOf(s).rfind("pattern.circle_diameter_m: must be in (0, ", 0), 0u) << ProblemOf(s);

  s = SmallStudio();
  s.rig->markers[2].color_class = "blue";
  EXPECT_EQ(ProblemOf(s), "rig.markers[2].color_class: unknown colour class 'blue' (rig.color_classes: red, green)");

  s = SmallStudio();
  s.rig->markers.pop_back();
  EXPECT_EQ(ProblemOf(s), "rig.markers: at least 3 markers are needed, got 2");

  s = SmallStudio();
  s.rig->markers[1].position_rig_m = s.rig->markers[0].position_rig_m + Eigen::Vector3d(0.01, 0, 0);
  EXPECT_EQ(ProblemOf(s), "rig.markers[1].position_rig_m: overlaps marker 'r0' (centres 0.01 m apart)");

  s = SmallStudio();
  s.rig->markers[1].diameter_m = -0.04;
  EXPECT_EQ(ProblemOf(s), "rig.markers[1].diameter_m: must be > 0 m, got -0.04");

  s = SmallStudio();
  s.rig->color_classes[1].hue_max_rad = 7.0;
  EXPECT_EQ(ProblemOf(s).rfind("rig.color_classes[1].hue_deg: each must be in [0, 360) deg", 0), 0u) << ProblemOf(s);

  s = SmallStudio();
  s.rig->color_classes[1].min_value = 1.5;
  EXPECT_EQ(ProblemOf(s), "rig.color_classes[1].min_value: must be in [0, 1], got 1.5");

  s = SmallStudio();
  s.rig->T_rig_cam_sigma = PoseSigma{0.01, 0.001};
  EXPECT_EQ(ProblemOf(s), "rig.T_rig_cam_sigma: given without rig.T_rig_cam");
  s.rig->T_rig_cam = Rigid3d::Identity();
  EXPECT_EQ(ProblemOf(s), "valid");
  s.rig->T_rig_cam_sigma->rotation_rad = 0.0;
  EXPECT_EQ(ProblemOf(s), "rig.T_rig_cam_sigma.rotation_deg: must be > 0 deg, got 0");

  s = SmallStudio();
  s.radiometric_alpha = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ProblemOf(s), "radiometric_alpha: must be finite");

  s = SmallStudio();
  s.version = 2;
  EXPECT_EQ(ProblemOf(s), "format: unsupported version 2 (this build reads 1)");
}

TEST(StudioTest, MarkersTouchingALineWithinAMillimetreAreCollinear) {
  Studio s = SmallStudio();
  s.rig->markers = {
      {"r0", "red", {0, 0, 0}, 0.04}, {"g0", "green", {0.15, 0.0009, 0}, 0.04}, {"r1", "red", {0.3, 0, 0}, 0.04}};
  EXPECT_EQ(ProblemOf(s).rfind("rig.markers: the markers are (nearly) collinear", 0), 0u) << ProblemOf(s);
  s.rig->markers[1].position_rig_m.y() = 0.0011;  // 1.1 mm off the line: accepted
  EXPECT_EQ(ProblemOf(s), "valid");
}

TEST(StudioTest, Z85Keys) {
  EXPECT_TRUE(IsZ85Key("rq:rM>}U?@Lns47E1%kR.o@n%FcmmsL/@{H8]yf7"));
  EXPECT_FALSE(IsZ85Key("rq:rM>}U?@Lns47E1%kR.o@n%FcmmsL/@{H8]yf"));   // 39 characters
  EXPECT_FALSE(IsZ85Key("rq:rM>}U?@Lns47E1%kR.o@n%FcmmsL/@{H8]yf "));  // space is not Z85
}

TEST(StudioTest, ValidPoseChecks) {
  std::string why;
  Rigid3d t = Rigid3d::FromAngleAxisTranslation(0.3 * Eigen::Vector3d(1, 2, 3).normalized(), {1, 2, 3});
  EXPECT_TRUE(IsValidPose(t, &why)) << why;
  t.rotation.coeffs() *= 1 + 1e-6;
  EXPECT_FALSE(IsValidPose(t, &why));
  EXPECT_EQ(why.rfind("the rotation quaternion is not unit", 0), 0u) << why;
  t.rotation.normalize();
  t.translation.x() = std::nan("");
  EXPECT_FALSE(IsValidPose(t, &why));
  EXPECT_EQ(why, "the pose has non-finite entries");
}

}  // namespace
}  // namespace lightcap
