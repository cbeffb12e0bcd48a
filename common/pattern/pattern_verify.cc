// Appearance checks of chessboard and circle-grid detections (pattern_verify.h).
#include "common/pattern/pattern_verify.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

namespace lightcap {
namespace {

// Grey levels: a ring or a window with less spread than this is flat paper (8-bit sensor noise is 1–3 levels).
constexpr double kMinContrast = 8.0;
// Samples on the ring around a corner.
constexpr int kRingSamples = 32;
// The ring's radius as a fraction of the distance to the nearest grid neighbour: inside the corner's four squares
// (which are at least that wide) with room for 1–2 px of blur on a 20 px square.
constexpr double kRingFraction = 0.3;
// A corner is a saddle when the second angular harmonic carries this much of the ring's variance. Four equal
// sectors give 8/π² = 0.81; perspective (sectors of 60° and 120°) 0.6; blur keeps it (a blurred square wave is
// even more sinusoidal). Measured (tests/common/pattern): OpenCV's left/right01–14 and the ROS fisheye boards
// ≥ 0.55 at every corner; the "corners" read on acircles1.png ≤ 0.3 at most of them.
constexpr double kMinSaddleHarmonic = 0.4;
// A neighbouring cell pair alternates when its parity-signed difference exceeds this fraction of the board's
// median difference (a lit dark square stays darker than its lit neighbours; glare takes one or two cells).
constexpr double kMinAlternation = 0.3;
// Fraction of corners / cell pairs / circles that must pass: a real board loses a few to glare or a fleck.
constexpr double kMinPassFraction = 0.8;
// Measured / printed disc area: blur, the soft threshold at mid-level and a homography that ignores distortion
// move it by tens of percent (rendered grids 0.9–1.1, OpenCV's acircles photos 1.1–1.4 with the tests' nominal
// diameter); a wrong circle_diameter_m in studio.yaml or squares taken for circles are ≥ 2.5× off.
constexpr double kMinAreaRatio = 0.4;
constexpr double kMaxAreaRatio = 2.5;
// Fourth angular harmonic of the disc's mass once its moment ellipse is whitened to a circle (MeasureDisc): 0 for
// an ellipse, 4/π − 1 = 0.142 for a square; pixel quantisation and noise leave a few hundredths on real circles.
constexpr double kMaxEllipseMismatch = 0.07;
// Mean weight (circle level = 1) on the outer 1.5 px of a circle's window: ~0 for a disc with the target around it
// (circles of D ≤ 0.9·√2·spacing stay off it), ~1 for the paper between circles.
constexpr double kMaxRingShare = 0.25;

// Bilinear sample; NaN outside the image.
double Sample(const cv::Mat& g, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= g.cols || y0 + 1 >= g.rows) return std::nan("");
  const double fx = x - x0, fy = y - y0;
  const uchar* r0 = g.ptr<uchar>(y0);
  const uchar* r1 = g.ptr<uchar>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string Percent(double fraction) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%.0f %%", 100.0 * fraction);
  return buf;
}

std::string SizeText(const CalibrationPattern& p) { return PatternSizeText(p.rows, p.cols); }

// Share of the ring's variance in its second angular harmonic; -1 when the ring leaves the image or is flat.
double SaddleHarmonic(const cv::Mat& grey, cv::Point2f c, double radius) {
  double ring[kRingSamples];
  double mean = 0, lo = 1e9, hi = -1e9;
  for (int k = 0; k < kRingSamples; ++k) {
    const double a = 2.0 * M_PI * k / kRingSamples;
    ring[k] = Sample(grey, c.x + radius * std::cos(a), c.y + radius * std::sin(a));
    if (!std::isfinite(ring[k])) return -1.0;
    mean += ring[k] / kRingSamples;
    lo = std::min(lo, ring[k]);
    hi = std::max(hi, ring[k]);
  }
  if (hi - lo < kMinContrast) return -1.0;
  std::complex<double> x2 = 0;
  double var = 0;
  for (int k = 0; k < kRingSamples; ++k) {
    const double d = ring[k] - mean;
    x2 += d * std::polar(1.0, -4.0 * M_PI * k / kRingSamples);
    var += d * d;
  }
  // Parseval: Σ d² = (1/N) Σ_k |X_k|²; harmonics +2 and −2 together hold 2|X_2|²/N.
  return 2.0 * std::norm(x2) / (kRingSamples * var);
}

// Median grey level of a cell (the quad of corners (r, c)…(r+1, c+1)): its centre and four points towards its
// corners, so that a blurred edge or a fleck does not decide it. NaN when it leaves the image.
double CellLevel(const cv::Mat& grey, const std::vector<cv::Point2f>& p, cv::Size size, int r, int c) {
  const cv::Point2f q[4] = {p[r * size.width + c], p[r * size.width + c + 1], p[(r + 1) * size.width + c],
                            p[(r + 1) * size.width + c + 1]};
  const cv::Point2f m = 0.25f * (q[0] + q[1] + q[2] + q[3]);
  std::vector<double> s = {Sample(grey, m.x, m.y)};
  for (const cv::Point2f& k : q) s.push_back(Sample(grey, m.x + 0.35 * (k.x - m.x), m.y + 0.35 * (k.y - m.y)));
  for (double v : s) {
    if (!std::isfinite(v)) return std::nan("");
  }
  return Median(s);
}

// Fraction of neighbouring cell pairs whose difference has the chessboard parity's sign (with enough contrast).
// 1 when the board has fewer than two cells (nothing to compare: the saddle test alone decides).
double AlternationFraction(const cv::Mat& grey, const std::vector<cv::Point2f>& p, cv::Size size) {
  const int cr = size.height - 1, cc = size.width - 1;
  std::vector<double> level(static_cast<std::size_t>(cr * cc));
  for (int r = 0; r < cr; ++r) {
    for (int c = 0; c < cc; ++c) level[r * cc + c] = CellLevel(grey, p, size, r, c);
  }
  std::vector<double> v;  // parity-signed differences
  for (int r = 0; r < cr; ++r) {
    for (int c = 0; c < cc; ++c) {
      const double sign = ((r + c) % 2 == 0) ? 1.0 : -1.0;
      if (c + 1 < cc) v.push_back(sign * (level[r * cc + c] - level[r * cc + c + 1]));
      if (r + 1 < cr) v.push_back(sign * (level[r * cc + c] - level[(r + 1) * cc + c]));
    }
  }
  if (v.empty()) return 1.0;
  std::vector<double> finite;
  for (double x : v) {
    if (std::isfinite(x)) finite.push_back(x);
  }
  if (finite.empty()) return 0.0;
  const double med = Median(finite);
  const double s = med >= 0 ? 1.0 : -1.0;
  std::vector<double> mag;
  for (double x : finite) mag.push_back(std::abs(x));
  const double contrast = Median(mag);
  if (contrast < kMinContrast) return 0.0;
  int pass = 0;
  for (double x : v) {
    if (std::isfinite(x) && s * x > kMinAlternation * contrast) ++pass;
  }
  return static_cast<double>(pass) / static_cast<double>(v.size());
}

// One circle: measured area (px², soft threshold at mid-level), the fourth harmonic of its whitened shape, and
// whether its window's outer ring is background. false when the window leaves the image or has no contrast.
bool MeasureDisc(const cv::Mat& grey, cv::Point2f c, double radius, double expected_area, bool dark, double* area,
                 double* mismatch, bool* isolated) {
  const int r_int = static_cast<int>(std::ceil(radius));
  const int cx = cvRound(c.x), cy = cvRound(c.y);
  if (cx - r_int < 0 || cy - r_int < 0 || cx + r_int >= grey.cols || cy + r_int >= grey.rows) return false;
  const double r2 = radius * radius;
  std::vector<double> samples;
  for (int y = cy - r_int; y <= cy + r_int; ++y) {
    for (int x = cx - r_int; x <= cx + r_int; ++x) {
      if ((x - c.x) * (x - c.x) + (y - c.y) * (y - c.y) <= r2) samples.push_back(grey.at<uchar>(y, x));
    }
  }
  if (samples.size() < 9) return false;
  // The circle's level from a quantile inside the disc's expected share of the window; the paper's from the
  // other end. A disc of 12 % of the window (D = spacing/2) is thus measured on its own pixels, not on its edge.
  const double share = std::clamp(expected_area / static_cast<double>(samples.size()), 0.0, 1.0);
  const double q = std::clamp(0.3 * share, 0.01, 0.05);
  std::sort(samples.begin(), samples.end());
  const auto at = [&](double f) { return samples[static_cast<std::size_t>(f * (samples.size() - 1))]; };
  const double circle = dark ? at(q) : at(1.0 - q), paper = dark ? at(0.95) : at(0.05);
  if (std::abs(paper - circle) < kMinContrast) return false;
  const double mid = 0.5 * (circle + paper), band = 0.75 * std::abs(paper - circle);
  const double sign = dark ? 1.0 : -1.0;
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, ring_w = 0;
  int ring_n = 0;
  const double ring2 = (radius - 1.5) * (radius - 1.5);
  std::vector<cv::Vec3d> pix;  // x, y, weight
  for (int y = cy - r_int; y <= cy + r_int; ++y) {
    for (int x = cx - r_int; x <= cx + r_int; ++x) {
      const double dx = x - c.x, dy = y - c.y;
      if (dx * dx + dy * dy > r2) continue;
      const double w = std::clamp(0.5 + sign * (mid - grey.at<uchar>(y, x)) / band, 0.0, 1.0);
      pix.emplace_back(x, y, w);
      if (dx * dx + dy * dy > ring2) {
        ring_w += w;
        ++ring_n;
      }
      sw += w;
      sx += w * x;
      sy += w * y;
    }
  }
  if (!(sw > 1.0)) return false;
  // A disc lies inside its window (radius half the distance to the nearest centre) with the target around it: the
  // window's outer ring is the other level. The gaps between dark circles, read as "light circles" by the inverted
  // detector, are not isolated: their ring is mostly paper.
  *isolated = ring_n > 0 && ring_w / ring_n < kMaxRingShare;
  const double mx = sx / sw, my = sy / sw;
  for (const cv::Vec3d& p : pix) {
    const double dx = p[0] - mx, dy = p[1] - my;
    sxx += p[2] * dx * dx;
    sxy += p[2] * dx * dy;
    syy += p[2] * dy * dy;
  }
  sxx /= sw;
  sxy /= sw;
  syy /= sw;
  const double det = sxx * syy - sxy * sxy;
  if (!(det > 0)) return false;
  // Whitened by C^(-1/2) an ellipse is a circle, whose mass has no fourth angular harmonic; a square (and a
  // merged pair, a chessboard square's touching corners) keeps one: |∫ e^{4iθ} dA| / A = 4/π − 1 = 0.142 for a
  // square. θ is the angle in the whitened frame: with C = V diag(λ) Vᵀ, the whitened
  // point is diag(λ)^(-1/2) Vᵀ x.
  const double tr = sxx + syy, disc_term = std::sqrt(std::max(0.0, 0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy));
  const double l1 = 0.5 * tr + disc_term, l2 = 0.5 * tr - disc_term;
  if (!(l2 > 0)) return false;
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);  // eigenvector of l1
  const double ca = std::cos(angle), sa = std::sin(angle);
  std::complex<double> f4 = 0;
  for (const cv::Vec3d& p : pix) {
    const double dx = p[0] - mx, dy = p[1] - my;
    const double u = (ca * dx + sa * dy) / std::sqrt(l1), v = (-sa * dx + ca * dy) / std::sqrt(l2);
    if (u == 0 && v == 0) continue;
    f4 += p[2] * std::polar(1.0, 4.0 * std::atan2(v, u));
  }
  *mismatch = std::abs(f4) / sw;
  *area = sw;
  return true;
}

}  // namespace

std::vector<double> GridNeighbourDistances(const std::vector<cv::Point2f>& p, cv::Size size) {
  std::vector<double> d(p.size(), HUGE_VAL);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      const int i = r * size.width + c;
      if (c + 1 < size.width) {
        const double dij = cv::norm(p[i] - p[i + 1]);
        d[i] = std::min(d[i], dij);
        d[i + 1] = std::min(d[i + 1], dij);
      }
      if (r + 1 < size.height) {
        const double dij = cv::norm(p[i] - p[i + size.width]);
        d[i] = std::min(d[i], dij);
        d[i + size.width] = std::min(d[i + size.width], dij);
      }
    }
  }
  return d;
}

PatternAppearance VerifyChessboardAppearance(const cv::Mat& grey, const CalibrationPattern& pattern,
                                             const std::vector<cv::Point2f>& corners) {
  PatternAppearance out;
  const cv::Size size = pattern.PatternSize();
  if (static_cast<int>(corners.size()) != size.area() || grey.type() != CV_8UC1) {
    out.why = "internal: " + std::to_string(corners.size()) + " corners for a " + SizeText(pattern) + " board";
    return out;
  }
  const std::vector<double> nn = GridNeighbourDistances(corners, size);
  int saddles = 0;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    if (SaddleHarmonic(grey, corners[i], kRingFraction * nn[i]) >= kMinSaddleHarmonic) ++saddles;
  }
  out.saddle_fraction = static_cast<double>(saddles) / static_cast<double>(corners.size());
  out.alternation_fraction = AlternationFraction(grey, corners, size);
  out.ok = out.saddle_fraction >= kMinPassFraction && out.alternation_fraction >= kMinPassFraction;
  if (!out.ok) {
    out.why = "the " + SizeText(pattern) + " 'chessboard' found is not one: " +
              std::to_string(static_cast<int>(corners.size()) - saddles) + " of " +
              std::to_string(corners.size()) + " corners are no saddle (dark-light-dark-light around them), " +
              Percent(out.alternation_fraction) + " of neighbouring squares alternate dark/light (need " +
              Percent(kMinPassFraction) + " of both)";
  }
  return out;
}

PatternAppearance VerifyCircleGridAppearance(const cv::Mat& grey, const CalibrationPattern& pattern,
                                             const std::vector<cv::Point2f>& centers, bool dark_circles) {
  PatternAppearance out;
  const std::vector<Eigen::Vector3d> object = pattern.ObjectPoints();
  if (centers.size() != object.size() || centers.size() < 4 || grey.type() != CV_8UC1) {
    out.why = "internal: " + std::to_string(centers.size()) + " centres for a " + SizeText(pattern) + " grid";
    return out;
  }
  std::vector<cv::Point2f> plane;
  for (const Eigen::Vector3d& p : object) plane.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  cv::Mat H;
  try {
    H = cv::findHomography(plane, centers, 0);
  } catch (const cv::Exception&) {
    H.release();
  }
  if (H.empty()) {
    out.why = "the " + SizeText(pattern) + " circle grid found is not a planar grid (no homography)";
    return out;
  }
  const double radius_m = 0.5 * pattern.circle_diameter_m;
  std::vector<double> nn(centers.size(), HUGE_VAL);
  for (std::size_t i = 0; i < centers.size(); ++i) {
    for (std::size_t j = i + 1; j < centers.size(); ++j) {
      const double d = cv::norm(centers[i] - centers[j]);
      nn[i] = std::min(nn[i], d);
      nn[j] = std::min(nn[j], d);
    }
  }
  std::vector<double> ratios, mismatches;
  int discs = 0, isolated_count = 0;
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const double X = plane[i].x, Y = plane[i].y;
    const double w = H.at<double>(2, 0) * X + H.at<double>(2, 1) * Y + H.at<double>(2, 2);
    const double u = (H.at<double>(0, 0) * X + H.at<double>(0, 1) * Y + H.at<double>(0, 2)) / w;
    const double v = (H.at<double>(1, 0) * X + H.at<double>(1, 1) * Y + H.at<double>(1, 2)) / w;
    const double j00 = (H.at<double>(0, 0) - u * H.at<double>(2, 0)) / w;
    const double j01 = (H.at<double>(0, 1) - u * H.at<double>(2, 1)) / w;
    const double j10 = (H.at<double>(1, 0) - v * H.at<double>(2, 0)) / w;
    const double j11 = (H.at<double>(1, 1) - v * H.at<double>(2, 1)) / w;
    const double expected = M_PI * radius_m * radius_m * std::abs(j00 * j11 - j01 * j10);
    double area = 0, mismatch = 0;
    bool isolated = false;
    if (!std::isfinite(nn[i]) || !std::isfinite(expected) || expected <= 0 ||
        !MeasureDisc(grey, centers[i], 0.5 * nn[i], expected, dark_circles, &area, &mismatch, &isolated)) {
      continue;
    }
    const double ratio = area / expected;
    ratios.push_back(ratio);
    mismatches.push_back(mismatch);
    if (isolated) ++isolated_count;
    if (isolated && ratio >= kMinAreaRatio && ratio <= kMaxAreaRatio && mismatch <= kMaxEllipseMismatch) ++discs;
  }
  out.disc_fraction = static_cast<double>(discs) / static_cast<double>(centers.size());
  out.median_area_ratio = ratios.empty() ? 0.0 : Median(ratios);
  out.median_ellipse_mismatch = mismatches.empty() ? 1.0 : Median(mismatches);
  out.ok = out.disc_fraction >= kMinPassFraction;
  if (!out.ok) {
    char buf[400];
    std::snprintf(buf, sizeof(buf),
                  "the %s circle grid found is not one of %s discs of the printed diameter: %d of %zu points are "
                  "(%d isolated, median area %.2f x that of circle_diameter_m %.4g m, median non-elliptic share "
                  "%.2f; need %.0f %% of the points isolated, within %.1f-%.1f x and <= %.2f)",
                  SizeText(pattern).c_str(), dark_circles ? "dark" : "light", discs, centers.size(), isolated_count,
                  out.median_area_ratio, pattern.circle_diameter_m, out.median_ellipse_mismatch,
                  100.0 * kMinPassFraction, kMinAreaRatio, kMaxAreaRatio, kMaxEllipseMismatch);
    out.why = buf;
  }
  return out;
}

}  // namespace lightcap
