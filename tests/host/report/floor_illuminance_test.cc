// The floor illuminance model against closed forms: one light straight down (E = I/h² under it, the cos³ law off
// the axis), the cut-off, lights behind the surface, the grid, and the map comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>

#include "host/report/floor_illuminance.h"

namespace lightcap::report {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kDeg = std::numbers::pi / 180.0;

// A light h above the origin aiming straight down, cut-off φ0: I(φ) = k2·(1 − (φ/φ0)²)·scale.
SpotLight Down(double h, double k2, double cutoff_rad, double scale = 1.0) {
  return {"L", {0, 0, h}, {0, 0, -1}, -k2 / (cutoff_rad * cutoff_rad), k2, scale};
}

// Under the light: E = I(0)/h²; at a horizontal distance r the ray leaves at φ = atan(r/h), the distance is h/cos φ
// and the incidence is φ, so E = I(φ)·cos³φ/h². A handful of operations per value: 16 ε relative.
TEST(FloorIlluminance, OneLightStraightDownFollowsTheInverseSquareAndCosineCubedLaws) {
  const double h = 3.0, k2 = 937.5, cutoff = 40 * kDeg;
  const std::vector<SpotLight> lights{Down(h, k2, cutoff, 2.0)};
  const double e0 = Illuminance(lights, {0, 0, 0});
  EXPECT_NEAR(e0, 2.0 * k2 / (h * h), 16 * kEps * e0);
  for (const double r : {0.1, 0.5, 1.0, 2.0, 2.5}) {
    for (const double azimuth : {0.0, 1.0, 2.5}) {
      const double phi = std::atan(r / h);
      const double expected = 2.0 * k2 * (1 - (phi / cutoff) * (phi / cutoff)) * std::pow(std::cos(phi), 3) / (h * h);
      const double e = Illuminance(lights, {r * std::cos(azimuth), r * std::sin(azimuth), 0});
      EXPECT_NEAR(e, expected, 64 * kEps * e0) << "r " << r;
    }
  }
  // Beyond the cut-off (atan(r/h) > 40° ⇔ r > 2.517 m) the floor is dark.
  EXPECT_EQ(Illuminance(lights, {2.6, 0, 0}), 0.0);
  // A light under the floor, or on it, lights nothing on its top side; two lights add.
  EXPECT_EQ(Illuminance({Down(-1.0, k2, cutoff)}, {0, 0, 0}), 0.0);
  EXPECT_EQ(Illuminance({Down(0.0, k2, cutoff)}, {1, 0, 0}), 0.0);
  EXPECT_NEAR(Illuminance({Down(h, k2, cutoff), Down(h, k2, cutoff)}, {0.3, 0.2, 0}),
              2 * Illuminance({Down(h, k2, cutoff)}, {0.3, 0.2, 0}), 16 * kEps * e0);
  // A wall facing the light (normal towards it) under the beam: E = I(φ)/d² with full incidence.
  const SpotLight side{"S", {0, 0, 0}, {1, 0, 0}, -k2 / (cutoff * cutoff), k2, 1.0};
  EXPECT_NEAR(Illuminance({side}, {2, 0, 0}, {-1, 0, 0}), k2 / 4, 16 * kEps * k2);
}

// The grid covers the requested box with whole cells, centred on it; cells widen past max_cells; the map holds
// Illuminance at the cell centres, row iy = y.
TEST(FloorIlluminance, GridAndMap) {
  const FloorGrid g = MakeFloorGrid({-3.5, -3.0}, {3.5, 3.1}, 0.02, 600);
  EXPECT_EQ(g.nx, 350);
  EXPECT_EQ(g.ny, 305);
  EXPECT_NEAR(g.x0_m, -3.5, 1e-12);
  EXPECT_NEAR(g.CellCentre(0, 0).y(), -3.0 + 0.01, 1e-12);
  const FloorGrid coarse = MakeFloorGrid({0, 0}, {30, 10}, 0.02, 600);
  EXPECT_NEAR(coarse.cell_m, 0.05, 1e-15);
  EXPECT_EQ(coarse.nx, 600);
  const std::vector<SpotLight> lights{
      {"A", {0.4, -0.3, 2.0}, Eigen::Vector3d(0.2, 0.1, -1).normalized(), -800, 500, 1}};
  const FloorGrid small = MakeFloorGrid({-1, -1}, {1, 1}, 0.1);
  const cv::Mat map = FloorIlluminance(lights, small);
  ASSERT_EQ(map.rows, small.ny);
  ASSERT_EQ(map.cols, small.nx);
  for (int iy = 0; iy < small.ny; iy += 3)
    for (int ix = 0; ix < small.nx; ix += 3)
      EXPECT_EQ(map.at<double>(iy, ix), Illuminance(lights, small.CellCentre(ix, iy)));
}

// The comparison: identical maps differ by 0; a map 1 % brighter everywhere by exactly 1 % RMS and max; cells darker
// than the threshold are not compared.
TEST(FloorIlluminance, CompareMaps) {
  cv::Mat truth(20, 30, CV_64F);
  for (int r = 0; r < truth.rows; ++r)
    for (int c = 0; c < truth.cols; ++c) truth.at<double>(r, c) = 1.0 + r * c;
  MapDifference d = CompareMaps(truth.clone(), truth);
  EXPECT_EQ(d.rms_relative, 0.0);
  EXPECT_EQ(d.max_abs_of_peak, 0.0);
  EXPECT_GT(d.cells, 0);
  d = CompareMaps(truth * 1.01, truth);
  EXPECT_NEAR(d.rms_relative, 0.01, 1e-14);
  EXPECT_NEAR(d.max_abs_relative, 0.01, 1e-14);
  EXPECT_NEAR(d.max_abs_of_peak, 0.01, 1e-14);
  d = CompareMaps(truth, truth, 0.5);  // peak 1 + 19·29 = 552: cells ≥ 276 only
  int expected = 0;
  for (int r = 0; r < truth.rows; ++r)
    for (int c = 0; c < truth.cols; ++c) expected += truth.at<double>(r, c) >= 276 ? 1 : 0;
  EXPECT_EQ(d.cells, expected);
  EXPECT_EQ(cv::countNonZero(d.lit), expected);
}

}  // namespace
}  // namespace lightcap::report
