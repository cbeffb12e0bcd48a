// Light blobs in a linear HDR fisheye probe image (docs/lights.md "Blob detection").
#include "host/lights/blob_detector.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <variant>

#include "common/base/error.h"
#include "common/camera/kannala_brandt.h"

namespace lightcap::lights {
namespace {

// Rec. 709 luminance weights of linear R, G, B.
constexpr double kWeightR = 0.2126;
constexpr double kWeightG = 0.7152;
constexpr double kWeightB = 0.0722;

// Non-zero inside the image circle shrunk by `margin_px` (and inside the rectangle by margin_px): a pixel's
// distorted normalised radius θd = |((u − cx)/fx, (v − cy)/fy)| is at most θd(θmax) − margin/max(fx, fy)
// (θd(θ) increases up to MaxValidTheta, so this is θ ≤ θmax).
cv::Mat CircleMask(const CameraIntrinsics& camera, double max_field_angle_rad, int margin_px) {
  const double* p = camera.params.data();
  const double theta_max = std::min(max_field_angle_rad, KannalaBrandt::MaxValidTheta(p));
  const double fx = p[0], fy = p[1], cx = p[2], cy = p[3];
  const double limit = KannalaBrandt::ThetaD(p, theta_max) - margin_px / std::max(fx, fy);
  cv::Mat mask(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  if (limit <= 0) return mask;
  const double limit2 = limit * limit;
  for (int v = margin_px; v < camera.height - margin_px; ++v) {
    uint8_t* row = mask.ptr<uint8_t>(v);
    const double dy = (v - cy) / fy;
    for (int u = margin_px; u < camera.width - margin_px; ++u) {
      const double dx = (u - cx) / fx;
      row[u] = dx * dx + dy * dy <= limit2 ? 255 : 0;
    }
  }
  return mask;
}

// The flux-weighted mean direction of a blob (DESIGN §2.4: the ray to the light's centre) as a pixel. A pixel's
// value is radiance, its flux ∝ value × its solid angle Ω, so the mean of the pixels' bearings weighted by
// w·Ω is the axis of a uniformly bright disc in angle (the sphere of a lamp) exactly, where the pixel-space
// centroid is off by the fisheye's distortion across the disc (up to 0.13 px on the default studio's lamps).
// Ω of a pixel is |(c11 − c00) × (c10 − c01)| / 2 of its corners' unit bearings, its bearing the normalised sum
// of the four. nullopt when some corner does not unproject (not inside the image circle: never for a kept blob).
std::optional<Eigen::Vector2d> RayCentroid(const CameraIntrinsics& camera, const cv::Rect& roi, const cv::Mat& grown,
                                           const cv::Mat& weights) {
  const int w = roi.width + 1;
  std::vector<Eigen::Vector3d> corners(static_cast<std::size_t>(w) * (roi.height + 1));
  std::vector<uint8_t> needed(corners.size(), 0);
  for (int v = 0; v < roi.height; ++v) {
    const uint8_t* g = grown.ptr<uint8_t>(v);
    for (int u = 0; u < roi.width; ++u)
      if (g[u] != 0)
        for (const int k : {v * w + u, v * w + u + 1, (v + 1) * w + u, (v + 1) * w + u + 1}) needed[k] = 1;
  }
  for (int v = 0; v <= roi.height; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * w + u;
      if (needed[k] == 0) continue;
      const Eigen::Vector2d corner(roi.x + u - 0.5, roi.y + v - 0.5);
      if (!Unproject(camera, corner, &corners[k]).ok()) return std::nullopt;
    }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v = 0; v < roi.height; ++v) {
    const uint8_t* g = grown.ptr<uint8_t>(v);
    const double* wt = weights.ptr<double>(v);
    for (int u = 0; u < roi.width; ++u) {
      if (g[u] == 0) continue;
      const Eigen::Vector3d& c00 = corners[v * w + u];
      const Eigen::Vector3d& c10 = corners[v * w + u + 1];
      const Eigen::Vector3d& c01 = corners[(v + 1) * w + u];
      const Eigen::Vector3d& c11 = corners[(v + 1) * w + u + 1];
      const double solid_angle = 0.5 * (c11 - c00).cross(c10 - c01).norm();
      sum += wt[u] * solid_angle * (c00 + c10 + c01 + c11).normalized();
    }
  }
  if (!(sum.norm() > 0)) return std::nullopt;
  return Project(camera, sum.normalized());
}

double Median(std::vector<float>* values) {
  if (values->empty()) return 0.0;
  const auto mid = values->begin() + static_cast<std::ptrdiff_t>(values->size() / 2);
  std::nth_element(values->begin(), mid, values->end());
  return *mid;
}

}  // namespace

bool BlobDetectorOptions::Check(std::string* why) const {
  const auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(threshold_rel > 0 && threshold_rel < 1)) return fail("threshold_rel must be in (0, 1)");
  if (!(min_background_factor >= 1)) return fail("min_background_factor must be >= 1");
  if (!(max_background_factor >= min_background_factor))
    return fail("max_background_factor must be >= min_background_factor");
  if (!(min_area_px >= 1)) return fail("min_area_px must be >= 1");
  if (grow_px < 0 || grow_px > 50) return fail("grow_px must be in [0, 50]");
  if (background_ring_px < 1 || background_ring_px > 50) return fail("background_ring_px must be in [1, 50]");
  if (!(min_peak_contrast >= 1)) return fail("min_peak_contrast must be >= 1");
  if (!(hot_pixel_ratio > 1)) return fail("hot_pixel_ratio must be > 1");
  if (!(max_field_angle_rad > 0 && max_field_angle_rad <= std::numbers::pi))
    return fail("max_field_angle_rad must be in (0, pi]");
  if (border_margin_px < 0) return fail("border_margin_px must be >= 0");
  if (!(saturation_level > 0)) return fail("saturation_level must be > 0");
  return true;
}

cv::Mat LinearLuminance(const cv::Mat& hdr_bgr) {
  cv::Mat y(hdr_bgr.rows, hdr_bgr.cols, CV_32FC1);
  for (int v = 0; v < hdr_bgr.rows; ++v) {
    const cv::Vec3f* in = hdr_bgr.ptr<cv::Vec3f>(v);
    float* out = y.ptr<float>(v);
    for (int u = 0; u < hdr_bgr.cols; ++u)
      out[u] = static_cast<float>(kWeightB * in[u][0] + kWeightG * in[u][1] + kWeightR * in[u][2]);
  }
  return y;
}

BlobDetection DetectBlobs(const cv::Mat& hdr, const CameraIntrinsics& fisheye, const BlobDetectorOptions& options,
                          const cv::Mat& saturated_mask, const std::string& name_for_errors) {
  std::string why;
  if (!options.Check(&why)) throw InputError(name_for_errors + ": blob detector options: " + why);
  if (!std::holds_alternative<KannalaBrandt>(fisheye.model) || !ValidateIntrinsics(fisheye, &why))
    throw InputError(name_for_errors + ": the probe camera is not a valid kannala_brandt camera" +
                     (why.empty() ? "" : " (" + why + ")"));
  if (hdr.type() != CV_32FC3)
    throw InputError(name_for_errors + ": not a 3-channel 32-bit float linear image (type " +
                     std::to_string(hdr.type()) + ")");
  if (hdr.cols != fisheye.width || hdr.rows != fisheye.height)
    throw InputError(name_for_errors + ": image is " + std::to_string(hdr.cols) + "x" + std::to_string(hdr.rows) +
                     ", the probe camera is " + std::to_string(fisheye.width) + "x" + std::to_string(fisheye.height));
  if (!saturated_mask.empty() && (saturated_mask.type() != CV_8UC1 || saturated_mask.size() != hdr.size()))
    throw InputError(name_for_errors + ": the saturation mask is not CV_8UC1 of the image's size");
  for (int v = 0; v < hdr.rows; ++v) {
    const float* row = hdr.ptr<float>(v);
    for (int i = 0; i < 3 * hdr.cols; ++i)
      if (!std::isfinite(row[i]))
        throw InputError(name_for_errors + ": pixel (" + std::to_string(i / 3) + ", " + std::to_string(v) + ") is " +
                         (std::isnan(row[i]) ? "NaN" : "infinite") + ": not a valid linear HDR image");
  }

  BlobDetection out;
  cv::Mat lum = LinearLuminance(hdr);
  const cv::Mat circle = CircleMask(fisheye, options.max_field_angle_rad, 0);
  const cv::Mat inner = CircleMask(fisheye, options.max_field_angle_rad, options.border_margin_px);
  lum.setTo(cv::Scalar(0), circle == 0);

  // Robust levels: median over the circle (every 3rd pixel of every 3rd row: ~2.7 M of 24 M), max of the median.
  std::vector<float> samples;
  samples.reserve(static_cast<std::size_t>(lum.total() / 9 + 1));
  for (int v = 0; v < lum.rows; v += 3) {
    const float* row = lum.ptr<float>(v);
    const uint8_t* in = circle.ptr<uint8_t>(v);
    for (int u = 0; u < lum.cols; u += 3)
      if (in[u] != 0) samples.push_back(row[u]);
  }
  out.background = Median(&samples);
  cv::Mat filtered;
  cv::medianBlur(lum, filtered, 3);
  double max_value = 0.0;
  cv::minMaxLoc(filtered, nullptr, &max_value);
  out.robust_max = std::max(0.0, max_value);
  double threshold = options.threshold_rel * out.robust_max;
  if (out.background > 0)
    threshold = std::clamp(threshold, options.min_background_factor * out.background,
                           options.max_background_factor * out.background);
  out.threshold = threshold;
  if (!(out.robust_max > 0) || !(threshold > 0)) return out;  // a black image: no light

  // Hot pixels: above T and > ratio × the largest 8-neighbour; replaced by that neighbour value.
  cv::Mat ring_kernel = cv::Mat::ones(3, 3, CV_8UC1);
  ring_kernel.at<uint8_t>(1, 1) = 0;
  cv::Mat neighbour_max;
  cv::dilate(lum, neighbour_max, ring_kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  for (int v = 0; v < lum.rows; ++v) {
    float* row = lum.ptr<float>(v);
    const float* nmax = neighbour_max.ptr<float>(v);
    for (int u = 0; u < lum.cols; ++u)
      if (row[u] > threshold && row[u] > options.hot_pixel_ratio * std::max(0.0f, nmax[u])) {
        row[u] = nmax[u];
        ++out.hot_pixels;
      }
  }

  cv::Mat above = lum > threshold;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(above, labels, stats, centroids, 8, CV_32S);
  out.num_components = n - 1;
  const int reach = options.grow_px + options.background_ring_px;
  const cv::Rect image_rect(0, 0, lum.cols, lum.rows);
  for (int label = 1; label < n; ++label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area < options.min_area_px) {
      ++out.rejected_small;
      continue;
    }
    const cv::Rect box(stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
                       stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT));
    const cv::Rect roi =
        cv::Rect(box.x - reach, box.y - reach, box.width + 2 * reach, box.height + 2 * reach) & image_rect;
    const cv::Mat roi_labels = labels(roi);
    const cv::Mat own = roi_labels == label;
    const cv::Mat others = (roi_labels != label) & (roi_labels != 0);
    cv::Mat grown = own.clone();
    if (options.grow_px > 0) {
      const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, {2 * options.grow_px + 1, 2 * options.grow_px + 1});
      cv::dilate(own, grown, k, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
      grown &= ~others;
    }
    cv::Mat outer;
    const cv::Mat k_ring = cv::getStructuringElement(
        cv::MORPH_RECT, {2 * options.background_ring_px + 1, 2 * options.background_ring_px + 1});
    cv::dilate(grown, outer, k_ring, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    const cv::Mat ring = outer & ~grown & ~others & circle(roi);

    // Cut by the image circle or the rectangle: some grown pixel (or ring pixel: its ring would be cut) is
    // outside the inner mask, or the ROI had to be clipped to the image.
    const bool clipped = roi.width != box.width + 2 * reach || roi.height != box.height + 2 * reach;
    if (clipped || cv::countNonZero(outer & ~inner(roi)) > 0) {
      ++out.rejected_border;
      continue;
    }
    const cv::Mat roi_lum = lum(roi);
    std::vector<float> ring_values;
    double peak = 0.0;
    for (int v = 0; v < roi.height; ++v) {
      const float* y = roi_lum.ptr<float>(v);
      const uint8_t* r = ring.ptr<uint8_t>(v);
      const uint8_t* o = own.ptr<uint8_t>(v);
      for (int u = 0; u < roi.width; ++u) {
        if (r[u] != 0) ring_values.push_back(y[u]);
        if (o[u] != 0) peak = std::max(peak, static_cast<double>(y[u]));
      }
    }
    if (out.background > 0 && peak < options.min_peak_contrast * out.background) {
      ++out.rejected_dim;
      continue;
    }
    const double b = std::max(0.0, Median(&ring_values));
    double sum = 0.0, sum_x = 0.0, sum_y = 0.0;
    cv::Mat weights(roi.height, roi.width, CV_64FC1, cv::Scalar(0));
    bool saturated = false;
    for (int v = 0; v < roi.height; ++v) {
      const float* y = roi_lum.ptr<float>(v);
      const uint8_t* g = grown.ptr<uint8_t>(v);
      const cv::Vec3f* rgb = hdr.ptr<cv::Vec3f>(roi.y + v) + roi.x;
      const uint8_t* sat = saturated_mask.empty() ? nullptr : saturated_mask.ptr<uint8_t>(roi.y + v) + roi.x;
      for (int u = 0; u < roi.width; ++u) {
        if (g[u] == 0) continue;
        const double w = y[u] - b;
        weights.at<double>(v, u) = w;
        sum += w;
        sum_x += w * (roi.x + u);
        sum_y += w * (roi.y + v);
        saturated = saturated || (sat != nullptr && sat[u] != 0) ||
                    std::max({rgb[u][0], rgb[u][1], rgb[u][2]}) >= options.saturation_level;
      }
    }
    if (!(sum > 0) || !(peak > b)) {
      ++out.rejected_dark;
      continue;
    }
    session::ProbeBlob blob;
    // The ray centroid; the pixel-space one only if a corner fell outside the model (cannot for a kept blob).
    blob.centroid_px = RayCentroid(fisheye, roi, grown, weights).value_or(Eigen::Vector2d(sum_x / sum, sum_y / sum));
    blob.brightness_sum = sum / (1.0 - b / peak);
    blob.area_px = area;
    blob.saturated = saturated;
    out.blobs.push_back(blob);
    out.details.push_back({peak, b, cv::countNonZero(grown)});
  }
  // Raster order (session::SortBlobsRaster's: y, then x), the details with them.
  std::vector<std::size_t> order(out.blobs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    const Eigen::Vector2d& a = out.blobs[i].centroid_px;
    const Eigen::Vector2d& c = out.blobs[j].centroid_px;
    return a.y() != c.y() ? a.y() < c.y() : a.x() < c.x();
  });
  std::vector<session::ProbeBlob> blobs;
  std::vector<BlobDetail> details;
  for (const std::size_t i : order) {
    blobs.push_back(out.blobs[i]);
    details.push_back(out.details[i]);
  }
  out.blobs = std::move(blobs);
  out.details = std::move(details);
  return out;
}

}  // namespace lightcap::lights
