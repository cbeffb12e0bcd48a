// GoogleMock matchers for Rigid3d poses, NaN-safe (a NaN anywhere never matches), for every test binary.
#pragma once

#include <gmock/gmock.h>

#include <cmath>
#include <ostream>

#include "common/geometry/rigid3.h"
#include "common/geometry/rotation.h"

namespace lightcap::testing {

// Matches a Rigid3d whose rotation is within rot_tol_rad (geodesic angle, radians) and whose translation is
// within trans_tol_m (Euclidean, metres) of expected. A non-finite value in the actual or expected pose never
// matches (every comparison is written as !(error <= tol), which is true for NaN). On a mismatch the
// explanation gives both errors.
//   EXPECT_THAT(T_world_cam, Rigid3dNear(T_world_cam_true, 1e-9, 1e-9));
class Rigid3dNearMatcher {
 public:
  using is_gtest_matcher = void;

  Rigid3dNearMatcher(const Rigid3d& expected, double rot_tol_rad, double trans_tol_m)
      : expected_(expected), rot_tol_rad_(rot_tol_rad), trans_tol_m_(trans_tol_m) {}

  bool MatchAndExplain(const Rigid3d& actual, ::testing::MatchResultListener* listener) const {
    if (!actual.rotation.coeffs().allFinite() || !actual.translation.allFinite()) {
      *listener << "which has a non-finite entry";
      return false;
    }
    if (!expected_.rotation.coeffs().allFinite() || !expected_.translation.allFinite()) {
      *listener << "but the expected pose has a non-finite entry";
      return false;
    }
    const double rot_err = RotationAngle(actual.rotation, expected_.rotation);
    const double trans_err = (actual.translation - expected_.translation).norm();
    *listener << "whose rotation error is " << rot_err << " rad and translation error is " << trans_err << " m";
    return !(!(rot_err <= rot_tol_rad_) || !(trans_err <= trans_tol_m_));
  }

  void DescribeTo(std::ostream* os) const {
    *os << "is within " << rot_tol_rad_ << " rad and " << trans_tol_m_ << " m of " << expected_;
  }
  void DescribeNegationTo(std::ostream* os) const {
    *os << "is not within " << rot_tol_rad_ << " rad and " << trans_tol_m_ << " m of " << expected_;
  }

 private:
  Rigid3d expected_;
  double rot_tol_rad_;
  double trans_tol_m_;
};

inline ::testing::Matcher<const Rigid3d&> Rigid3dNear(const Rigid3d& expected, double rot_tol_rad, double trans_tol_m) {
  return Rigid3dNearMatcher(expected, rot_tol_rad, trans_tol_m);
}

}  // namespace lightcap::testing
