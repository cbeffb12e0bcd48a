// Light blobs in a linear HDR fisheye probe image (DESIGN §2.3–2.4): threshold, components, B, centroid, rejects.
//
// Method (docs/lights.md "Blob detection"):
//   1. Luminance Y = 0.2126·R + 0.7152·G + 0.0722·B of the linear RGB (Rec. 709 / sRGB primaries). Pixels outside
//      the lens's image circle (field angle θ > max_field_angle_rad, from the Kannala–Brandt model) take no part.
//   2. Robust levels inside the circle: the background b0 = median of Y; the robust maximum = max of the 3×3
//      median-filtered Y (a hot pixel does not count). Threshold
//        T = clamp(threshold_rel · robust max, min_background_factor · b0, max_background_factor · b0)
//      (b0 ≤ 0: T = threshold_rel · robust max). So a background within min_background_factor of its median
//      never makes a blob, and a lamp whose radiance is ≥ 2·max_background_factor·b0 (5 stops above the
//      background with the defaults) always does, whatever else is in the image.
//   3. Hot pixels: above T and more than hot_pixel_ratio × the largest of their 8 neighbours; replaced by that
//      neighbour value (counted) before the components are formed.
//   4. 8-connected components of Y > T (cv::connectedComponentsWithStats).
//   5. Each component is grown by grow_px pixels (a square dilation, not into another component) so that its
//      faint skirt (edge pixels below T) is included; the local background b is the median of Y over a ring
//      background_ring_px wide around the grown region. Over the grown pixels p:
//        brightness_sum B = Σ (Y_p − b) / (1 − b/Y_max)   (Y_max the component's largest value: the lamp
//                                                        occludes the background behind it, see the .md)
//        centroid = the pixel of the ray Σ (Y_p − b)·Ω_p·d_p   (d_p the pixel's unit bearing, Ω_p its solid
//                   angle: the flux-weighted mean direction, exactly the axis of a uniformly bright disc in
//                   angle such as a spherical lamp, where the pixel-space centroid Σ (Y_p − b)·(x_p, y_p) / Σ (Y_p − b)
//                   is biased by the fisheye's distortion across the disc; OpenCV pixel convention: (0, 0) = centre
//                   of the top-left pixel)
//        area_px = the number of pixels of the component at the threshold.
//   6. Rejected (counted): components whose grown region comes within border_margin_px of the image circle or
//      of the image rectangle (cut by the border: B and centroid biased), fewer than min_area_px pixels,
//      a peak below min_peak_contrast × b0 (not a light: a window, a lit wall; b0 > 0 only), B ≤ 0.
//   7. saturated: some grown pixel has a channel ≥ saturation_level, or is set in the saturation mask (issue 9:
//      "saturated in the shortest exposure" from the brackets).
// Output in raster order of the centroids (session::SortBlobsRaster).
//
// Example:
//   const cv::Mat hdr = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);  // CV_32FC3, B G R
//   const BlobDetection d = DetectBlobs(hdr, probe.intrinsics, {}, {}, path);
//   for (const session::ProbeBlob& blob : d.blobs) ...
#pragma once

#include <limits>
#include <numbers>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/session/probe_files.h"

namespace lightcap::lights {

struct BlobDetectorOptions {
  double threshold_rel = 0.01;          // of the robust maximum, in (0, 1)
  double min_background_factor = 4.0;   // T ≥ this × background median (2 stops), ≥ 1
  double max_background_factor = 16.0;  // T ≤ this × background median (4 stops), ≥ min_background_factor
  double min_area_px = 9.0;             // smaller components are rejected (pixels at the threshold)
  double min_peak_contrast = 32.0;      // a blob's peak ≥ this × background median (5 stops), ≥ 1
  int grow_px = 3;                      // margin added around a component for B and the centroid, ≥ 0
  int background_ring_px = 3;           // width of the local-background ring, ≥ 1
  double hot_pixel_ratio = 4.0;         // > 1
  // The lens's image circle (the scenario's probe_field_of_view_deg / 2; 190° lens: 95°), radians; capped at
  // the model's MaxValidTheta.
  double max_field_angle_rad = 95.0 * std::numbers::pi / 180.0;
  int border_margin_px = 2;  // ≥ 0
  // Linear value at which a channel counts as clipped; +inf = never (float HDR without a mask).
  double saturation_level = std::numeric_limits<double>::infinity();

  bool Check(std::string* why) const;
};

// What a kept blob was measured from (diagnostics), parallel to BlobDetection::blobs.
struct BlobDetail {
  double peak = 0.0;              // the component's largest luminance
  double local_background = 0.0;  // b: median of the ring
  int grown_px = 0;               // pixels summed for B
};

struct BlobDetection {
  std::vector<session::ProbeBlob> blobs;  // raster order
  std::vector<BlobDetail> details;        // parallel to blobs
  double background = 0.0;                // b0, median luminance in the image circle
  double robust_max = 0.0;                // max of the 3×3 median-filtered luminance
  double threshold = 0.0;                 // T
  int num_components = 0;                 // above T, before the rejects
  int rejected_border = 0;
  int rejected_small = 0;
  int rejected_dim = 0;   // peak below min_peak_contrast × background
  int rejected_dark = 0;  // B ≤ 0 after the background
  int hot_pixels = 0;
};

// Detects the light blobs of `hdr` (CV_32FC3, B G R, linear; the size of `fisheye`, a kannala_brandt camera).
// `saturated_mask` (optional): CV_8UC1 of the same size, non-zero where the shortest exposure clips.
// Throws InputError naming `name_for_errors` for another type or size, a non-finite pixel (NaN/Inf: not a valid
// linear image; the first one's position is named) or invalid options.
BlobDetection DetectBlobs(const cv::Mat& hdr, const CameraIntrinsics& fisheye, const BlobDetectorOptions& options,
                          const cv::Mat& saturated_mask, const std::string& name_for_errors);

// Rec. 709 luminance of a linear B G R image (CV_32FC1).
cv::Mat LinearLuminance(const cv::Mat& hdr_bgr);

}  // namespace lightcap::lights
