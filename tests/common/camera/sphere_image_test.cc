// ProjectSphere: the silhouette centroid of a sphere against the closed form of a pinhole camera, and its use of
// the model's distortion.
#include "common/camera/sphere_image.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lightcap {
namespace {

CameraIntrinsics Pinhole(double f, std::vector<double> distortion = {0, 0, 0, 0, 0}) {
  CameraIntrinsics c;
  c.model = PinholeBrownConrady{};
  c.width = 1920;
  c.height = 1080;
  c.params = {f, f, 959.5, 539.5};
  c.params.insert(c.params.end(), distortion.begin(), distortion.end());
  return c;
}

// On the optical axis the silhouette is a circle about the projected centre.
TEST(ProjectSphere, OnTheAxisTheCentroidIsTheCentre) {
  const std::optional<SphereImage> s = ProjectSphere(Pinhole(1400), {0, 0, 2.0}, 0.02);
  ASSERT_TRUE(s);
  EXPECT_NEAR((s->centroid_px - s->centre_px).norm(), 0.0, 1e-9);
  // A circle of radius f·tan α, α = asin(r/d); the 512-gon's area is short by (1 − sin(2π/n)/(2π/n)) ≈ 2.5e-5.
  const double radius = 1400 * std::tan(std::asin(0.01));
  EXPECT_NEAR(s->area_px / (M_PI * radius * radius), 1.0, 3e-5);
}

// Off the axis, a pinhole camera images the sphere as an ellipse whose major axis runs radially from
// f·tan(θ − α) to f·tan(θ + α): its centroid is their midpoint, outwards of f·tan θ.
TEST(ProjectSphere, OffTheAxisTheCentroidIsTheEllipseCentre) {
  const double f = 1400, d = 1.5, r = 0.02, theta = 0.6;
  const Eigen::Vector3d c_cam = d * Eigen::Vector3d(std::sin(theta), 0, std::cos(theta));
  const std::optional<SphereImage> s = ProjectSphere(Pinhole(f), c_cam, r);
  ASSERT_TRUE(s);
  const double alpha = std::asin(r / d);
  const double expected = 0.5 * f * (std::tan(theta + alpha) + std::tan(theta - alpha));
  EXPECT_NEAR(s->centre_px.x() - 959.5, f * std::tan(theta), 1e-9);
  // The 512-gon's points are uniform on the 3-D circle, not on the ellipse: its centroid is off by O(1/n²) of the
  // radius (measured 6.3e-6 px here, a 19 px marker at 34° off the axis).
  EXPECT_NEAR(s->centroid_px.x() - 959.5, expected, 2e-5);
  EXPECT_NEAR(s->centroid_px.y(), 539.5, 1e-9);
  EXPECT_GT(s->centroid_px.x() - s->centre_px.x(), 0.1);  // outwards, by ≈ f·α²·tanθ·(1 + tan²θ) = 0.17 px
}

// With distortion the outline goes through the model: 128 points agree with 4096 to 1e-4 px (measured 2.2e-5 px:
// O(1/n²)), and the offset differs from the undistorted camera's.
TEST(ProjectSphere, DistortionMovesTheCentroid) {
  const CameraIntrinsics distorted = Pinhole(1400, {-0.2, 0.05, 1e-3, -1e-3, 0.0});
  const Eigen::Vector3d c_cam(0.9, -0.5, 1.6);
  const std::optional<SphereImage> a = ProjectSphere(distorted, c_cam, 0.02, 128);
  const std::optional<SphereImage> b = ProjectSphere(distorted, c_cam, 0.02, 4096);
  const std::optional<SphereImage> plain = ProjectSphere(Pinhole(1400), c_cam, 0.02, 4096);
  ASSERT_TRUE(a && b && plain);
  EXPECT_NEAR((a->centroid_px - b->centroid_px).norm(), 0.0, 1e-4);
  EXPECT_GT(((b->centroid_px - b->centre_px) - (plain->centroid_px - plain->centre_px)).norm(), 0.01);
}

TEST(ProjectSphere, RefusesACameraInsideTheSphere) {
  EXPECT_FALSE(ProjectSphere(Pinhole(1400), {0, 0, 0.01}, 0.02));
  EXPECT_FALSE(ProjectSphere(Pinhole(1400), {0, 0, 2.0}, 0.0));
}

}  // namespace
}  // namespace lightcap
