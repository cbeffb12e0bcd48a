// The illuminance the lights put on the studio floor (docs/report.md "Illuminance model"): inverse square law and
// the cosine of incidence over the quadratic fall-off of every light, on a grid of floor cells.
//
//   const FloorGrid grid = MakeFloorGrid({-3.5, -3}, {3.5, 3});      // 2 cm cells over 7 m × 6 m
//   const cv::Mat lux = FloorIlluminance(lights, grid);              // CV_64F, row 0 at the smallest y
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace lightcap::report {

// A spot light as the illuminance model sees it (DESIGN §2.5): I(φ) = scale·max(0, k1·φ² + k2) for φ < φ0 =
// √(−k2/k1), 0 beyond, φ = ∠(direction, P − L) in radians. k1 < 0, k2 > 0 in lights.json's units; `scale` turns
// them into candela (the photometric reference's candela_per_unit) or is 1 (relative units).
struct SpotLight {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();   // L, world
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();  // unit beam axis, world
  double k1 = -1.0;
  double k2 = 1.0;
  double scale = 1.0;

  // I(φ) in candela (or relative), φ in radians; 0 from the cut-off on.
  double Intensity(double phi_rad) const;
};

// E(P) = Σ_j I_j(φ_j)·max(0, n·(L_j − P))/d_j³ with d_j = ‖L_j − P‖: I·cos(incidence)/d² summed over the lights,
// on a surface through P with unit normal n (the floor: +z). Lux when the intensities are candela. A light on the
// surface or behind it adds nothing; never NaN for finite lights.
double Illuminance(const std::vector<SpotLight>& lights, const Eigen::Vector3d& p_world,
                   const Eigen::Vector3d& normal = Eigen::Vector3d::UnitZ());

// Square cells on the floor (z = 0): cell (ix, iy) has its centre at (x0 + (ix + ½)·cell, y0 + (iy + ½)·cell).
struct FloorGrid {
  double x0_m = 0.0, y0_m = 0.0, cell_m = 0.02;
  int nx = 0, ny = 0;

  Eigen::Vector3d CellCentre(int ix, int iy) const;
  double Width() const { return nx * cell_m; }
  double Height() const { return ny * cell_m; }
};

// The cells covering [lo, hi] (metres, x and y): cell_m wide, or wider so that neither side has more than max_cells.
FloorGrid MakeFloorGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m = 0.02,
                        int max_cells = 600);

// Illuminance at every cell centre: CV_64F, ny rows × nx columns, row iy / column ix as in FloorGrid.
cv::Mat FloorIlluminance(const std::vector<SpotLight>& lights, const FloorGrid& grid);

// An estimated map against the true one, where the true illuminance is at least min_fraction of its peak (the lit
// floor; darker cells make relative figures meaningless and are masked).
struct MapDifference {
  cv::Mat relative;  // CV_64F: (E_est − E_true)/E_true where lit, 0 elsewhere
  cv::Mat lit;       // CV_8U: 255 where compared
  double min_fraction = 0.05;
  double peak_true = 0.0;         // max of the true map
  int cells = 0;                  // cells compared
  double rms_relative = 0.0;      // RMS of (E_est − E_true)/E_true over them
  double max_abs_relative = 0.0;  // max |E_est − E_true|/E_true over them
  double max_abs_of_peak = 0.0;   // max |E_est − E_true| over the whole map, / peak_true
};

// Both maps of the same grid (InputError-free: a size mismatch is a bug, std::logic_error).
MapDifference CompareMaps(const cv::Mat& estimated, const cv::Mat& truth, double min_fraction = 0.05);

}  // namespace lightcap::report
