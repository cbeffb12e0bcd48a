// Floor illuminance from the lights' fall-off models (docs/report.md "Illuminance model").
#include "host/report/floor_illuminance.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lightcap::report {

double SpotLight::Intensity(double phi_rad) const {
  if (!(k1 < 0.0) || !(k2 > 0.0)) return 0.0;
  const double cutoff = std::sqrt(-k2 / k1);
  if (!(phi_rad < cutoff)) return 0.0;
  return scale * (k1 * phi_rad * phi_rad + k2);
}

double Illuminance(const std::vector<SpotLight>& lights, const Eigen::Vector3d& p_world,
                   const Eigen::Vector3d& normal) {
  double e = 0.0;
  for (const SpotLight& l : lights) {
    const Eigen::Vector3d to_light = l.position_m - p_world;
    const double d = to_light.norm();
    const double cos_incidence = normal.dot(to_light);  // × d
    if (!(d > 0.0) || !(cos_incidence > 0.0)) continue;
    // φ = angle between the beam axis and P − L; atan2 of |a×b| and a·b stays accurate near 0 and π.
    const Eigen::Vector3d from_light = -to_light;
    const double phi = std::atan2(l.direction.cross(from_light).norm(), l.direction.dot(from_light));
    e += l.Intensity(phi) * cos_incidence / (d * d * d);
  }
  return e;
}

Eigen::Vector3d FloorGrid::CellCentre(int ix, int iy) const {
  return {x0_m + (ix + 0.5) * cell_m, y0_m + (iy + 0.5) * cell_m, 0.0};
}

FloorGrid MakeFloorGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m, int max_cells) {
  FloorGrid g;
  const Eigen::Vector2d size = (hi - lo).cwiseMax(Eigen::Vector2d::Constant(cell_m));
  g.cell_m = std::max(cell_m, size.maxCoeff() / std::max(1, max_cells));
  g.nx = std::max(1, static_cast<int>(std::ceil(size.x() / g.cell_m - 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil(size.y() / g.cell_m - 1e-9)));
  // Centred on the requested box.
  g.x0_m = 0.5 * (lo.x() + hi.x()) - 0.5 * g.nx * g.cell_m;
  g.y0_m = 0.5 * (lo.y() + hi.y()) - 0.5 * g.ny * g.cell_m;
  return g;
}

cv::Mat FloorIlluminance(const std::vector<SpotLight>& lights, const FloorGrid& grid) {
  cv::Mat map(grid.ny, grid.nx, CV_64F, cv::Scalar(0));
  for (int iy = 0; iy < grid.ny; ++iy) {
    double* row = map.ptr<double>(iy);
    for (int ix = 0; ix < grid.nx; ++ix) row[ix] = Illuminance(lights, grid.CellCentre(ix, iy));
  }
  return map;
}

MapDifference CompareMaps(const cv::Mat& estimated, const cv::Mat& truth, double min_fraction) {
  if (estimated.size() != truth.size() || estimated.type() != CV_64F || truth.type() != CV_64F)
    throw std::logic_error("CompareMaps: the maps differ in size or type");
  MapDifference d;
  d.min_fraction = min_fraction;
  d.relative = cv::Mat(truth.size(), CV_64F, cv::Scalar(0));
  d.lit = cv::Mat(truth.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < truth.rows; ++r)
    for (int c = 0; c < truth.cols; ++c) d.peak_true = std::max(d.peak_true, truth.at<double>(r, c));
  if (!(d.peak_true > 0.0)) return d;
  double sum2 = 0.0;
  for (int r = 0; r < truth.rows; ++r) {
    for (int c = 0; c < truth.cols; ++c) {
      const double t = truth.at<double>(r, c), e = estimated.at<double>(r, c);
      d.max_abs_of_peak = std::max(d.max_abs_of_peak, std::abs(e - t) / d.peak_true);
      if (!(t >= min_fraction * d.peak_true)) continue;
      const double rel = (e - t) / t;
      d.relative.at<double>(r, c) = rel;
      d.lit.at<uchar>(r, c) = 255;
      sum2 += rel * rel;
      d.max_abs_relative = std::max(d.max_abs_relative, std::abs(rel));
      ++d.cells;
    }
  }
  d.rms_relative = d.cells > 0 ? std::sqrt(sum2 / d.cells) : 0.0;
  return d;
}

}  // namespace lightcap::report
