// Asymmetric circle grid: OpenCV's findCirclesGrid, fallbacks where it fails, and grey-level centre refinement.
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/pattern/pattern_detector.h"
#include "common/pattern/pattern_verify.h"

namespace lightcap {
namespace {

// Smallest blob area (px²) the scaled detector accepts: a circle of ~3.4 px diameter. Smaller circles carry too
// few edge pixels for a useful centre (and are what noise makes).
constexpr double kMinBlobAreaPx = 9.0;
// Minimum contrast (grey levels) between a circle and its surround for the refinement to be trusted.
constexpr double kMinRefineContrast = 8.0;
// Refinement iterations: each re-centres the window; the bias towards the window centre shrinks geometrically by
// the background's share of the weight (< 0.1 in practice), so 6 steps reach < 1e-5 of the initial offset.
constexpr int kRefineIterations = 6;
// Width of the weight ramp as a fraction of the circle/surround contrast (from 12.5 % to 87.5 % of it). Measured on
// rendered grids with shading (tests/common/pattern): 0.5 → 0.010 px, 0.75 → 0.010 px, 1.0 → 0.07–0.18 px RMS
// (the shading then leaks into the weights); on OpenCV's real acircles images 0.75 agrees best with a homography.
constexpr double kRampFraction = 0.75;

cv::Ptr<cv::FeatureDetector> ScaledBlobDetector(cv::Size image_size, int num_points, bool dark_circles) {
  cv::SimpleBlobDetector::Params params;  // OpenCV's defaults, then the size limits follow the image
  params.minArea = static_cast<float>(kMinBlobAreaPx);
  // No circle of the grid can cover more than image_area / num_points (they are disjoint and all in view).
  params.maxArea = static_cast<float>(std::max(100.0, static_cast<double>(image_size.area()) / num_points));
  params.minDistBetweenBlobs = 3.0f;
  params.blobColor = dark_circles ? 0 : 255;
  return cv::SimpleBlobDetector::create(params);
}

bool TryFind(const cv::Mat& grey, cv::Size size, int flags, const cv::Ptr<cv::FeatureDetector>& detector,
             std::vector<cv::Point2f>* centers, std::string* error) {
  try {
    centers->clear();
    const bool found = cv::findCirclesGrid(grey, size, *centers, flags, detector);
    return found && static_cast<int>(centers->size()) == size.area();
  } catch (const cv::Exception& e) {
    *error = e.what();
    return false;
  }
}

// Distance from each centre to its nearest other centre (pixels).
std::vector<double> NearestDistances(const std::vector<cv::Point2f>& centers) {
  std::vector<double> d(centers.size(), HUGE_VAL);
  for (std::size_t i = 0; i < centers.size(); ++i) {
    for (std::size_t j = i + 1; j < centers.size(); ++j) {
      const double dij = std::hypot(centers[i].x - centers[j].x, centers[i].y - centers[j].y);
      d[i] = std::min(d[i], dij);
      d[j] = std::min(d[j], dij);
    }
  }
  return d;
}

// One circle's refined centre; false when unreliable (clipped window, low contrast, degenerate weights).
bool RefineOne(const cv::Mat& grey, double window_radius, cv::Point2d* center) {
  const cv::Point2d start = *center;
  const int r_int = static_cast<int>(std::ceil(window_radius));
  std::vector<double> samples;
  for (int it = 0; it < kRefineIterations; ++it) {
    const int cx = cvRound(center->x), cy = cvRound(center->y);
    if (cx - r_int - 1 < 0 || cy - r_int - 1 < 0 || cx + r_int + 1 >= grey.cols || cy + r_int + 1 >= grey.rows) {
      return false;
    }
    // Background and circle levels from the window's histogram: robust percentiles, not extremes.
    samples.clear();
    const double r2 = window_radius * window_radius;
    for (int y = cy - r_int; y <= cy + r_int; ++y) {
      const uchar* row = grey.ptr<uchar>(y);
      for (int x = cx - r_int; x <= cx + r_int; ++x) {
        const double dx = x - center->x, dy = y - center->y;
        if (dx * dx + dy * dy <= r2) samples.push_back(row[x]);
      }
    }
    if (samples.size() < 9) return false;
    const auto at = [&](double q) {
      auto nth = samples.begin() + static_cast<std::ptrdiff_t>(q * (samples.size() - 1));
      std::nth_element(samples.begin(), nth, samples.end());
      return *nth;
    };
    const double low = at(0.05), high = at(0.95);
    if (high - low < kMinRefineContrast) return false;
    // Polarity from the centre pixel: dark circles on a light target (OpenCV's) or the inverse.
    const bool dark = grey.at<uchar>(cy, cx) < 0.5 * (low + high);
    // Soft threshold around the mid level: weight 1 inside the circle, 0 outside, linear across the central
    // kRampFraction of the contrast. The ramp integrates a blurred or anti-aliased edge to its mid-level crossing,
    // and a shading gradient of the target (up to an eighth of the contrast across the window) leaves the
    // background at weight 0, where a weight proportional to darkness would pull towards the darker side.
    const double mid = 0.5 * (low + high), band = kRampFraction * (high - low);
    const double sign = dark ? 1.0 : -1.0;
    double sw = 0, sx = 0, sy = 0;
    // The outermost pixel ring of the window must be background: a circle-level pixel there means the window
    // does not hold the circle alone (the dark surround past the board's edge, a neighbour, or an ellipse longer
    // than the window under strong foreshortening), and the centroid would be pulled towards it.
    const double ring2 = (window_radius - 1.0) * (window_radius - 1.0);
    for (int y = cy - r_int; y <= cy + r_int; ++y) {
      const uchar* row = grey.ptr<uchar>(y);
      for (int x = cx - r_int; x <= cx + r_int; ++x) {
        const double dx = x - center->x, dy = y - center->y;
        const double d2 = dx * dx + dy * dy;
        if (d2 > r2) continue;
        const double w = std::clamp(0.5 + sign * (mid - row[x]) / band, 0.0, 1.0);
        if (d2 > ring2 && w > 0.5) return false;
        sw += w;
        sx += w * x;
        sy += w * y;
      }
    }
    if (!(sw > 0)) return false;
    *center = cv::Point2d(sx / sw, sy / sw);
  }
  return std::isfinite(center->x) && std::isfinite(center->y) &&
         std::hypot(center->x - start.x, center->y - start.y) < 0.25 * window_radius;
}

}  // namespace

int RefineCircleCenters(const cv::Mat& grey, cv::Size pattern_size, std::vector<cv::Point2f>* centers,
                        double* rms_shift_px) {
  (void)pattern_size;  // neighbours come from distances; the size is kept for callers that know partial grids
  *rms_shift_px = 0.0;
  if (centers->empty()) return 0;
  const std::vector<double> nn = NearestDistances(*centers);
  int rejected = 0;
  double sum_sq = 0;
  int moved = 0;
  for (std::size_t i = 0; i < centers->size(); ++i) {
    // A disc of half the nearest-neighbour distance holds this whole circle (circles are disjoint, so their radius
    // is below half that distance) and no part of a neighbour (its edge is farther than half the distance).
    if (!std::isfinite(nn[i]) || nn[i] < 4.0) {
      ++rejected;
      continue;
    }
    cv::Point2d c((*centers)[i].x, (*centers)[i].y);
    if (!RefineOne(grey, 0.5 * nn[i], &c)) {
      ++rejected;
      continue;
    }
    sum_sq += (c.x - (*centers)[i].x) * (c.x - (*centers)[i].x) + (c.y - (*centers)[i].y) * (c.y - (*centers)[i].y);
    ++moved;
    (*centers)[i] = cv::Point2f(static_cast<float>(c.x), static_cast<float>(c.y));
  }
  if (moved > 0) *rms_shift_px = std::sqrt(sum_sq / moved);
  return rejected;
}

PatternDetection DetectCircleGrid(const cv::Mat& grey, const CalibrationPattern& pattern,
                                  const PatternDetectorOptions& options) {
  PatternDetection out;
  const cv::Size size = pattern.PatternSize();
  std::vector<cv::Point2f> centers;
  std::string error, rejected;
  std::vector<std::string> tried;
  struct Attempt {
    PatternDetectionMethod method;
    int flags;
    bool dark;
    bool scaled;
  };
  std::vector<Attempt> attempts = {{PatternDetectionMethod::kOpenCvCircles, cv::CALIB_CB_ASYMMETRIC_GRID, true, false}};
  if (options.use_fallbacks) {
    attempts.push_back({PatternDetectionMethod::kScaledBlobCircles, cv::CALIB_CB_ASYMMETRIC_GRID, true, true});
    attempts.push_back({PatternDetectionMethod::kClusteringCircles,
                        cv::CALIB_CB_ASYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING, true, true});
    attempts.push_back({PatternDetectionMethod::kInvertedCircles, cv::CALIB_CB_ASYMMETRIC_GRID, false, true});
    attempts.push_back({PatternDetectionMethod::kInvertedCircles,
                        cv::CALIB_CB_ASYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING, false, true});
  }
  for (const Attempt& a : attempts) {
    const cv::Ptr<cv::FeatureDetector> detector = a.scaled
                                                      ? ScaledBlobDetector(grey.size(), pattern.NumPoints(), a.dark)
                                                      : cv::Ptr<cv::FeatureDetector>(cv::SimpleBlobDetector::create());
    tried.push_back(PatternDetectionMethodName(a.method));
    if (!TryFind(grey, size, a.flags, detector, &centers, &error)) continue;
    if (options.verify_appearance) {
      const PatternAppearance check = VerifyCircleGridAppearance(grey, pattern, centers, a.dark);
      if (!check.ok) {  // a lattice of something else: the next detector may still find the real grid
        rejected = check.why;
        continue;
      }
    }
    out.method = a.method;
    break;
  }
  if (out.method == PatternDetectionMethod::kNone) {
    out.message = "no " + PatternSizeText(pattern.rows, pattern.cols) +
                  " asymmetric circle grid found (tried";
    std::string last;
    for (const std::string& t : tried) {
      if (t != last) out.message += " " + t;
      last = t;
    }
    out.message += ")";
    if (!rejected.empty()) out.message += "; rejected: " + rejected;
    if (!error.empty()) out.message += "; OpenCV: " + error;
    return out;
  }
  if (options.refine_circle_centers) {
    out.num_refinements_rejected = RefineCircleCenters(grey, size, &centers, &out.refinement_rms_shift_px);
  }
  out.found = true;
  out.image_points.reserve(centers.size());
  out.point_ids.reserve(centers.size());
  for (std::size_t i = 0; i < centers.size(); ++i) {
    out.image_points.emplace_back(centers[i].x, centers[i].y);
    out.point_ids.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace lightcap
