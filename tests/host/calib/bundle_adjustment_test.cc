// Building blocks of the bundle adjustment: the pose manifold, the cost functor against OpenCV's projection, Zhang's
// closed form, projection failures counted and reported.
#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <cmath>

#include "common/geometry/rotation.h"
#include "host/calib/bundle_adjustment.h"
#include "host/calib/intrinsics_init.h"
#include "host/solve/pose_manifold.h"
#include "host/solve/reprojection_cost.h"
#include "host/calib/synthetic_scene.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

using solve::ReprojectionCost;
using solve::RightQuaternionManifold;

constexpr double kEps = std::numeric_limits<double>::epsilon();

TEST(RightQuaternionManifold, Invariants) {
  using namespace ceres;  // NOLINT: the macro names Ceres' matchers and Vector unqualified
  std::mt19937_64 rng = testing::TestRng();
  std::normal_distribution<double> n(0, 1);
  const RightQuaternionManifold manifold;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    Vector x(4), delta(3), y(4);
    x << q.w(), q.x(), q.y(), q.z();
    delta << 0.3 * n(rng), 0.3 * n(rng), 0.3 * n(rng);
    manifold.Plus(x.data(), delta.data(), y.data());
    // Ceres' own manifold checks (Plus/Minus inverse, Jacobians against numeric differentiation).
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, 1e-9);
  }
}

// Plus(q, ω) = q·Exp(ω): the rotation matrix is R(q)·R(ω), ω in the body frame.
TEST(RightQuaternionManifold, PerturbsOnTheRight) {
  const Eigen::Quaterniond q = AngleAxisToQuaternion(Eigen::Vector3d(0.3, -0.2, 1.1));
  const double x[4] = {q.w(), q.x(), q.y(), q.z()};
  const double w[3] = {0.01, 0.02, -0.03};
  double y[4];
  RightQuaternionManifold().Plus(x, w, y);
  const Eigen::Matrix3d expected = q.toRotationMatrix() * AngleAxisToRotationMatrix<double>(w);
  EXPECT_LT((Eigen::Quaterniond(y[0], y[1], y[2], y[3]).toRotationMatrix() - expected).norm(), 10 * kEps);
}

// The functor's projection equals cv::projectPoints (5-coefficient model) and cv::fisheye::projectPoints to 1e-9 px.
TEST(ReprojectionCost, MatchesOpenCvProjection) {
  const Rigid3d T_world_cam = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.1, -0.2, 0.05), {0.3, -0.1, -2.0});
  const Rigid3d T_world_pattern = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.2, 0.1, -0.3), {0.1, 0.2, 0.5});
  const double cam[7] = {T_world_cam.rotation.w(),   T_world_cam.rotation.x(),    T_world_cam.rotation.y(),
                         T_world_cam.rotation.z(),   T_world_cam.translation.x(), T_world_cam.translation.y(),
                         T_world_cam.translation.z()};
  const double pat[7] = {T_world_pattern.rotation.w(),    T_world_pattern.rotation.x(),
                         T_world_pattern.rotation.y(),    T_world_pattern.rotation.z(),
                         T_world_pattern.translation.x(), T_world_pattern.translation.y(),
                         T_world_pattern.translation.z()};
  const Eigen::Vector3d p(0.12, 0.08, 0);
  const Eigen::Vector3d p_cam = T_world_cam.Inverse() * (T_world_pattern * p);
  const cv::Mat rvec = cv::Mat::zeros(3, 1, CV_64F), tvec = cv::Mat::zeros(3, 1, CV_64F);
  {
    const double K[9] = {1400, 1390, 960, 540, -0.28, 0.1, 1e-4, -2e-4, -0.02};
    std::vector<cv::Point2d> uv;
    cv::projectPoints(std::vector<cv::Point3d>{{p_cam.x(), p_cam.y(), p_cam.z()}}, rvec, tvec,
                      cv::Matx33d(K[0], 0, K[2], 0, K[1], K[3], 0, 0, 1), std::vector<double>(K + 4, K + 9), uv);
    const ReprojectionCost<PinholeBrownConrady> cost(Eigen::Vector2d(uv[0].x, uv[0].y), 1.0, p);
    double r[2];
    ASSERT_TRUE(cost(K, cam, pat, r));
    EXPECT_LT(std::hypot(r[0], r[1]), 1e-9);
  }
  {
    const double K[12] = {1400, 1390, 960, 540, 0.5, 0.1, 1e-4, -2e-4, -0.02, 0.8, 0.12, 0.01};
    std::vector<cv::Point2d> uv;
    cv::projectPoints(std::vector<cv::Point3d>{{p_cam.x(), p_cam.y(), p_cam.z()}}, rvec, tvec,
                      cv::Matx33d(K[0], 0, K[2], 0, K[1], K[3], 0, 0, 1), std::vector<double>(K + 4, K + 12), uv);
    const ReprojectionCost<PinholeRational> cost(Eigen::Vector2d(uv[0].x, uv[0].y), 1.0, p);
    double r[2];
    ASSERT_TRUE(cost(K, cam, pat, r));
    EXPECT_LT(std::hypot(r[0], r[1]), 1e-9);
  }
  {
    const double K[8] = {600, 610, 960, 540, 0.02, -0.005, 0.001, -0.0002};
    std::vector<cv::Point2d> uv;
    cv::fisheye::projectPoints(std::vector<cv::Point3d>{{p_cam.x(), p_cam.y(), p_cam.z()}}, uv, cv::Vec3d(0, 0, 0),
                               cv::Vec3d(0, 0, 0), cv::Matx33d(K[0], 0, K[2], 0, K[1], K[3], 0, 0, 1),
                               cv::Vec4d(K[4], K[5], K[6], K[7]));
    const ReprojectionCost<KannalaBrandt> cost(Eigen::Vector2d(uv[0].x, uv[0].y), 1.0, p);
    double r[2];
    ASSERT_TRUE(cost(K, cam, pat, r));
    EXPECT_LT(std::hypot(r[0], r[1]), 1e-9);
  }
}

// Whitening: the residual is (projection − observation)/σ.
TEST(ReprojectionCost, WhitenedBySigma) {
  const double K[9] = {1000, 1000, 500, 400, 0, 0, 0, 0, 0};
  const double identity[7] = {1, 0, 0, 0, 0, 0, 0};
  const double pattern[7] = {1, 0, 0, 0, 0, 0, 2};
  const ReprojectionCost<PinholeBrownConrady> cost(Eigen::Vector2d(500 - 0.3, 400 + 0.4), 0.2, Eigen::Vector3d::Zero());
  double r[2];
  ASSERT_TRUE(cost(K, identity, pattern, r));
  EXPECT_NEAR(r[0], 0.3 / 0.2, 1e-12);
  EXPECT_NEAR(r[1], -0.4 / 0.2, 1e-12);
  // Behind the camera: outside the domain, reported as a failure.
  const double behind[7] = {1, 0, 0, 0, 0, 0, -2};
  EXPECT_FALSE(cost(K, identity, behind, r));
}

// Zhang's closed form is exact for noise-free homographies of a camera with the assumed principal point.
TEST(ZhangFocal, ExactOnNoiseFreeHomographies) {
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 1234, 0, 640, 0, 1250, 360, 0, 0, 1).finished();
  std::vector<Eigen::Matrix3d> H;
  for (const Eigen::Vector3d& aa :
       {Eigen::Vector3d(0.4, 0.1, 0.2), Eigen::Vector3d(-0.3, 0.5, -0.1), Eigen::Vector3d(0.2, -0.4, 0.3)}) {
    const Eigen::Matrix3d R = AngleAxisToRotationMatrix<double>(aa.data());
    Eigen::Matrix3d Rt;
    Rt << R.col(0), R.col(1), Eigen::Vector3d(0.1, -0.2, 3.0);
    H.push_back(K * Rt);
  }
  double fx = 0, fy = 0;
  ASSERT_TRUE(ZhangFocalWithPrincipalPoint(H, 640, 360, &fx, &fy));
  EXPECT_NEAR(fx, 1234, 1e-8);
  EXPECT_NEAR(fy, 1250, 1e-8);
  // Fronto-parallel views only: singular, reported as such.
  std::vector<Eigen::Matrix3d> frontal(2, K * Eigen::Matrix3d(Eigen::Vector3d(1, 1, 3).asDiagonal()));
  EXPECT_FALSE(ZhangFocalWithPrincipalPoint(frontal, 640, 360, &fx, &fy));
}

// A point that cannot be projected at the estimate (the view behind the camera) is listed in projection_failures,
// not silently zeroed; the rest solves normally.
TEST(BundleAdjustment, ProjectionFailuresAreReported) {
  SyntheticSceneOptions o;
  o.num_cameras = 2;
  o.num_views = 8;
  o.noise_sigma_px = 0;
  o.seed = testing::TestSeed();
  SyntheticScene scene = MakeSyntheticScene(o);
  // Camera 0 "sees" a view placed behind it.
  const int v = scene.data.NumViews();
  scene.data.view_names.push_back("behind");
  const Rigid3d& T_world_cam = scene.truth.T_world_cam[0];
  scene.truth.T_world_pattern.push_back(Rigid3d(T_world_cam.rotation, T_world_cam * Eigen::Vector3d(0, 0, -2.0)));
  PatternObservation bad;
  bad.camera = 0;
  bad.view = v;
  bad.sigma_px = 0.2;
  for (int i = 0; i < 5; ++i) {
    bad.image_points.emplace_back(900 + 10 * i, 500);
    bad.point_ids.push_back(i);
  }
  scene.data.observations.push_back(bad);
  CalibrationEstimate estimate = scene.truth;
  const BundleAdjustmentSummary s = BundleAdjust(scene.data, BundleAdjustmentOptions{}, &estimate);
  ASSERT_TRUE(s.success) << s.message;
  EXPECT_EQ(s.projection_failures.size(), 5u);
  for (const ProjectionFailure& f : s.projection_failures) {
    EXPECT_EQ(f.camera, 0);
    EXPECT_EQ(f.view, v);
  }
  EXPECT_LT(s.rms_px, 1e-6);
}

TEST(BundleAdjustment, OptionsCheck) {
  BundleAdjustmentOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.loss_scale_sigma = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("loss_scale_sigma"), std::string::npos);
  o = {};
  o.max_outlier_rounds = 0;
  EXPECT_FALSE(o.Check(&why));
  CalibrationData data;
  CalibrationEstimate e;
  o = {};
  o.num_threads = 0;
  EXPECT_NE(BundleAdjust(data, o, &e).message.find("num_threads"), std::string::npos);
}

}  // namespace
}  // namespace lightcap::calib
