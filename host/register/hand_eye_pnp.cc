// Hand-eye calibration's board poses: PnP of the pattern in one camera, and the circles' centroid correction.
#include "host/register/hand_eye_pnp.h"

#include <opencv2/calib3d.hpp>

#include <array>
#include <cmath>
#include <numbers>
#include <optional>

namespace lightcap::host {
namespace {

// Area centroid (pixels) of the image of a pattern circle (centre `centre`, diameter `diameter` in the pattern
// plane z = 0) in the camera at T_cam_pattern: its boundary through the exact camera model as a 64-gon, shoelace
// centroid. nullopt when a boundary point does not project.
std::optional<Eigen::Vector2d> ProjectedDiskCentroid(const CameraIntrinsics& camera, const Rigid3d& T_cam_pattern,
                                                     const Eigen::Vector3d& centre, double diameter) {
  constexpr int kSides = 64;
  std::array<Eigen::Vector2d, kSides> poly;
  for (int i = 0; i < kSides; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kSides;
    const Eigen::Vector3d p = centre + 0.5 * diameter * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    const std::optional<Eigen::Vector2d> uv = Project(camera, T_cam_pattern * p);
    if (!uv) return std::nullopt;
    poly[static_cast<std::size_t>(i)] = *uv;
  }
  double area2 = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = 0; i < kSides; ++i) {
    const Eigen::Vector2d& p = poly[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& q = poly[static_cast<std::size_t>((i + 1) % kSides)];
    const double cross = p.x() * q.y() - q.x() * p.y();
    area2 += cross;
    c += (p + q) * cross;
  }
  if (!(std::abs(area2) > 0)) return std::nullopt;
  return c / (3.0 * area2);
}

}  // namespace

// T_cam_pattern from pattern points by PnP on undistorted bearings (valid for any model while the points lie in
// front of the camera, z > 0): IPPE for the planar board. false when fewer than 4 points unproject in front.
bool PatternPnP(const CameraIntrinsics& camera, const std::vector<Eigen::Vector3d>& object,
                const std::vector<Eigen::Vector2d>& uv, Rigid3d* T_cam_pattern) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (std::size_t i = 0; i < uv.size(); ++i) {
    Eigen::Vector3d b;
    if (!Unproject(camera, uv[i], &b).ok() || !(b.z() > 0.1)) continue;
    obj.emplace_back(object[i].x(), object[i].y(), object[i].z());
    img.emplace_back(b.x() / b.z(), b.y() / b.z());
  }
  if (obj.size() < 4) return false;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
    return false;
  }
  const Eigen::Vector3d aa(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!aa.allFinite() || !t.allFinite()) return false;
  *T_cam_pattern = Rigid3d::FromAngleAxisTranslation(aa, t);
  return true;
}

// A circle detector finds the centroid of each circle's image, which is not the image of its centre (perspective
// and distortion): the difference, predicted at the board pose that the points themselves give (fisheye PnP), is
// subtracted, twice (the pose from the biased points is off by a fraction of the bias; a second pass takes the
// remainder to second order). Returns false (points unchanged) when no pose is found.
bool CorrectCircleCentroids(const CameraIntrinsics& camera, const CalibrationPattern& pattern,
                            const std::vector<int>& point_ids, std::vector<Eigen::Vector2d>* uv) {
  const std::vector<Eigen::Vector3d> all = pattern.ObjectPoints();
  std::vector<Eigen::Vector3d> object;
  for (const int id : point_ids) object.push_back(all[static_cast<std::size_t>(id)]);
  const std::vector<Eigen::Vector2d> detected = *uv;
  for (int pass = 0; pass < 2; ++pass) {
    Rigid3d T_cam_pattern;
    if (!PatternPnP(camera, object, *uv, &T_cam_pattern)) return false;
    std::vector<Eigen::Vector2d> corrected(detected.size());
    for (std::size_t k = 0; k < detected.size(); ++k) {
      const std::optional<Eigen::Vector2d> centroid =
          ProjectedDiskCentroid(camera, T_cam_pattern, object[k], pattern.circle_diameter_m);
      const std::optional<Eigen::Vector2d> centre = Project(camera, T_cam_pattern * object[k]);
      if (!centroid || !centre) return false;
      corrected[k] = detected[k] - (*centroid - *centre);
    }
    *uv = std::move(corrected);
  }
  return true;
}

}  // namespace lightcap::host
