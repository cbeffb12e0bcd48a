// Tests of the runtime camera model: names, intrinsics validation and the Project / Unproject dispatch.
#include "common/camera/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "tests/common/camera/camera_test_params.h"

namespace lightcap {
namespace {

CameraIntrinsics Witness() {
  return {PinholeBrownConrady{}, testing::kWitnessWidth, testing::kWitnessHeight,
          std::vector<double>(testing::kWitnessParams.begin(), testing::kWitnessParams.end())};
}

CameraIntrinsics Rational() {
  return {PinholeRational{}, testing::kWitnessWidth, testing::kWitnessHeight,
          std::vector<double>(testing::kRationalParams.begin(), testing::kRationalParams.end())};
}

CameraIntrinsics Probe() {
  return {KannalaBrandt{}, testing::kProbeWidth, testing::kProbeHeight,
          std::vector<double>(testing::kProbeParams.begin(), testing::kProbeParams.end())};
}

TEST(CameraModelTest, NamesAndParameterCountsRoundTrip) {
  for (const CameraModel& model :
       {CameraModel(PinholeBrownConrady{}), CameraModel(KannalaBrandt{}), CameraModel(PinholeRational{})}) {
    const auto back = CameraModelFromName(CameraModelName(model));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->index(), model.index());
  }
  EXPECT_EQ(CameraModelNumParams(PinholeBrownConrady{}), 9);
  EXPECT_EQ(CameraModelNumParams(KannalaBrandt{}), 8);
  EXPECT_FALSE(CameraModelFromName("fishy").has_value());
  EXPECT_EQ(CameraModelNumParams(PinholeRational{}), 12);
  EXPECT_EQ(CameraModelName(PinholeRational{}), "pinhole_rational");
  EXPECT_EQ(KnownCameraModelNames(), "pinhole_brown_conrady, kannala_brandt, pinhole_rational");
}

TEST(CameraModelTest, ValidateIntrinsicsSaysWhatIsWrong) {
  std::string why;
  EXPECT_TRUE(ValidateIntrinsics(Witness(), &why)) << why;
  EXPECT_TRUE(ValidateIntrinsics(Probe(), &why)) << why;
  EXPECT_TRUE(ValidateIntrinsics(Rational(), &why)) << why;
  CameraIntrinsics rational = Rational();
  rational.params.resize(9);
  EXPECT_FALSE(ValidateIntrinsics(rational, &why));
  EXPECT_EQ(why, "pinhole_rational expects 12 params (fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6), got 9");

  CameraIntrinsics camera = Probe();
  camera.params.resize(5);
  EXPECT_FALSE(ValidateIntrinsics(camera, &why));
  EXPECT_EQ(why, "kannala_brandt expects 8 params (fx fy cx cy k1 k2 k3 k4), got 5");

  camera = Witness();
  camera.params[6] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ValidateIntrinsics(camera, &why));
  EXPECT_EQ(why, "pinhole_brown_conrady param 6 is not finite");

  camera = Witness();
  camera.params[1] = 0;
  EXPECT_FALSE(ValidateIntrinsics(camera, &why));
  EXPECT_NE(why.find("focal lengths must be > 0"), std::string::npos) << why;

  camera = Witness();
  camera.height = 0;
  EXPECT_FALSE(ValidateIntrinsics(camera, &why));
  EXPECT_NE(why.find("image size"), std::string::npos) << why;
  EXPECT_FALSE(ValidateIntrinsics(camera, nullptr));
}

TEST(CameraModelTest, RuntimeProjectAndUnprojectAreTheModelsOwn) {
  const Eigen::Vector3d p_cam(0.4, -0.3, 2.0);
  for (const CameraIntrinsics& camera : {Witness(), Probe(), Rational()}) {
    SCOPED_TRACE(std::string(CameraModelName(camera.model)));
    const std::optional<Eigen::Vector2d> uv = Project(camera, p_cam);
    ASSERT_TRUE(uv.has_value());
    Eigen::Vector2d expected;
    Eigen::Vector3d bearing, expected_bearing;
    if (std::holds_alternative<PinholeBrownConrady>(camera.model)) {
      ASSERT_TRUE(PinholeBrownConrady::Project(camera.params.data(), p_cam.data(), expected.data()));
      ASSERT_TRUE(PinholeBrownConrady::Unproject(camera.params.data(), uv->data(), expected_bearing.data()).ok());
    } else if (std::holds_alternative<PinholeRational>(camera.model)) {
      ASSERT_TRUE(PinholeRational::Project(camera.params.data(), p_cam.data(), expected.data()));
      ASSERT_TRUE(PinholeRational::Unproject(camera.params.data(), uv->data(), expected_bearing.data()).ok());
    } else {
      ASSERT_TRUE(KannalaBrandt::Project(camera.params.data(), p_cam.data(), expected.data()));
      ASSERT_TRUE(KannalaBrandt::Unproject(camera.params.data(), uv->data(), expected_bearing.data()).ok());
    }
    EXPECT_EQ(*uv, expected);
    const UnprojectStatus status = Unproject(camera, *uv, &bearing);
    ASSERT_TRUE(status.ok()) << status.ToString();
    EXPECT_EQ(bearing, expected_bearing);
    EXPECT_FALSE(Project(camera, Eigen::Vector3d(0, 0, -1)).has_value());  // behind / straight back
  }
}

TEST(CameraModelTest, WrongParameterCountIsRefusedNotRead) {
  CameraIntrinsics camera = Witness();
  camera.params.pop_back();
  EXPECT_FALSE(Project(camera, Eigen::Vector3d(0, 0, 1)).has_value());
  Eigen::Vector3d bearing;
  const UnprojectStatus status = Unproject(camera, Eigen::Vector2d(10, 10), &bearing);
  EXPECT_EQ(status.code, UnprojectCode::kInvalidArgument);
  EXPECT_TRUE(std::isnan(bearing.x()));
  EXPECT_STREQ(UnprojectCodeName(status.code), "invalid_argument");
}

// A downscaled camera sees every ray at the same place of the smaller image: p' = (p + 0.5)/factor − 0.5.
TEST(CameraModelTest, DownscaledIntrinsicsKeepTheRaysOfEveryPixel) {
  for (const CameraIntrinsics& full : {Witness(), Probe(), Rational()}) {
    for (const int factor : {2, 4}) {
      const CameraIntrinsics small = DownscaledIntrinsics(full, factor);
      EXPECT_EQ(small.width, full.width / factor);
      EXPECT_EQ(small.height, full.height / factor);
      for (const Eigen::Vector3d& ray : {Eigen::Vector3d(0.1, -0.2, 1.0), Eigen::Vector3d(-0.3, 0.25, 1.0)}) {
        const auto a = Project(full, ray), b = Project(small, ray);
        ASSERT_TRUE(a && b);
        EXPECT_NEAR(b->x(), (a->x() + 0.5) / factor - 0.5, 1e-9);
        EXPECT_NEAR(b->y(), (a->y() + 0.5) / factor - 0.5, 1e-9);
      }
    }
  }
}

}  // namespace
}  // namespace lightcap
