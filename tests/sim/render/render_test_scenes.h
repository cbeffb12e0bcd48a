// Cameras, patterns and helpers shared by the renderer tests: exact projected-region centroids, HSV, sums.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"

namespace lightcap::sim::testing {

// A 1920×1080 witness camera with mild barrel distortion (docs/examples/studio.yaml's w0).
inline CameraIntrinsics MildWitness() {
  return CameraIntrinsics{PinholeBrownConrady{}, 1920, 1080,
                          {1402.5, 1401.8, 961.2, 538.7, -0.081, 0.021, 0.0002, -0.0001, 0.0}};
}
// A 1920×1080 witness camera with strong distortion (k1 = −0.28, a wide C-mount zoom).
inline CameraIntrinsics StrongWitness() {
  return CameraIntrinsics{PinholeBrownConrady{}, 1920, 1080, {1400.0, 1398.5, 962.3, 538.7, -0.28, 0.1, 1e-4, -1.2e-4, -0.02}};
}
// The probe lens of docs/examples/studio.yaml scaled to 1500×1000 (¼ of 6000×4000), for fast tests.
inline CameraIntrinsics SmallProbe() {
  return CameraIntrinsics{KannalaBrandt{}, 1500, 1000, {318.3, 318.3, 750.0, 500.0, 0.021, -0.0048, 0.0011, -0.00021}};
}
// The full-size probe of docs/examples/studio.yaml (6000×4000).
inline CameraIntrinsics FullProbe() {
  return CameraIntrinsics{KannalaBrandt{}, 6000, 4000, {1273.2, 1273.2, 3000.0, 2000.0, 0.021, -0.0048, 0.0011, -0.00021}};
}

// OpenCV's asymmetric circle grid (11 rows of 4), 40 mm spacing, 30 mm circles (docs/examples/studio.yaml).
inline CalibrationPattern AcirclesPattern() {
  CalibrationPattern p;
  p.kind = PatternKind::kAsymmetricCircles;
  p.rows = 11;
  p.cols = 4;
  p.spacing_m = 0.04;
  p.circle_diameter_m = 0.03;
  return p;
}

// T_world_pattern placing the pattern's centre at `centre_cam` of a camera at the world origin (T_world_cam =
// identity), rotated by angle-axis `aa` about that centre (pattern x, y along camera x, y when aa = 0).
inline Rigid3d PatternPose(const CalibrationPattern& p, const Eigen::Vector3d& centre_cam, const Eigen::Vector3d& aa) {
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  const std::vector<Eigen::Vector3d> pts = p.ObjectPoints();
  for (const auto& q : pts) mid += q;
  mid /= static_cast<double>(pts.size());
  const Rigid3d R = Rigid3d::FromAngleAxisTranslation(aa, Eigen::Vector3d::Zero());
  return Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d::Zero(), centre_cam) * R *
         Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d::Zero(), -mid);
}

// The image region of a planar disc (centre c, radius r, in the plane spanned by e1, e2; camera frame) as a
// dense polygon of its projected boundary (forward Project, independent of the renderer's inverse mapping).
inline std::vector<Eigen::Vector2d> ProjectedDiscBoundary(const CameraIntrinsics& camera, const Eigen::Vector3d& c,
                                                          const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                                          double r, int n = 8192) {
  std::vector<Eigen::Vector2d> poly;
  for (int k = 0; k < n; ++k) {
    const double phi = 2 * std::numbers::pi * k / n;
    const auto uv = Project(camera, c + r * (std::cos(phi) * e1 + std::sin(phi) * e2));
    if (uv) poly.push_back(*uv);
  }
  return poly;
}

// Area (px²) and centroid of a simple polygon (shoelace / Green's theorem).
inline double PolygonAreaCentroid(const std::vector<Eigen::Vector2d>& poly, Eigen::Vector2d* centroid) {
  double a2 = 0, cx = 0, cy = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    const double cross = p.x() * q.y() - q.x() * p.y();
    a2 += cross;
    cx += (p.x() + q.x()) * cross;
    cy += (p.y() + q.y()) * cross;
  }
  if (centroid != nullptr) *centroid = Eigen::Vector2d(cx / (3 * a2), cy / (3 * a2));
  return 0.5 * std::abs(a2);
}

// Weighted centroid of weight(pixel) over a window (inclusive pixel bounds, clipped to the image).
template <typename Weight>
Eigen::Vector2d WeightedCentroid(const cv::Mat& image, int x0, int y0, int x1, int y1, Weight weight, double* total = nullptr) {
  double s = 0, sx = 0, sy = 0;
  for (int y = std::max(0, y0); y <= std::min(image.rows - 1, y1); ++y) {
    for (int x = std::max(0, x0); x <= std::min(image.cols - 1, x1); ++x) {
      const double w = weight(image, x, y);
      s += w;
      sx += w * x;
      sy += w * y;
    }
  }
  if (total != nullptr) *total = s;
  return Eigen::Vector2d(sx / s, sy / s);
}

// Per-channel sum of a CV_32FC3 image over a rectangle, in double.
inline cv::Vec3d SumRect(const cv::Mat& image, cv::Rect r) {
  r &= cv::Rect(0, 0, image.cols, image.rows);
  cv::Vec3d s(0, 0, 0);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const cv::Vec3f* row = image.ptr<cv::Vec3f>(y);
    for (int x = r.x; x < r.x + r.width; ++x) {
      for (int c = 0; c < 3; ++c) s[c] += row[x][c];
    }
  }
  return s;
}

}  // namespace lightcap::sim::testing
