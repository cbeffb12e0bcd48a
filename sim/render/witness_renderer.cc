// Witness frame rendering: exact inverse-mapped board and spheres, supersampled on edge pixels only.
#include "sim/render/witness_renderer.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sim/render/srgb.h"

namespace lightcap::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Pixel footprints are treated as the convex hull of their corners' images, grown by this fraction of their
// size: the true footprint's sides bow by the lens's curvature over one pixel, orders of magnitude less.
constexpr double kFootprintGrowth = 0.02;
// Bounding boxes of projected outlines: samples per outline and the margin (pixels) around them.
constexpr int kOutlineSamples = 96;
constexpr int kBoxMarginPx = 2;
// Background: evaluated on a grid this much coarser than the image, then upsampled bilinearly.
constexpr int kBackgroundGridPx = 8;

struct Box {  // pixel index ranges [x0, x1] × [y0, y1], inclusive
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool Empty() const { return x1 < x0 || y1 < y0; }
};

// A marker sphere in the camera frame.
struct Sphere {
  Eigen::Vector3d c;       // centre, camera frame
  double r2 = 0;           // radius²
  double c2 = 0;           // |c|²
  Eigen::Vector3d axis;    // c/|c|
  double alpha = 0;        // angular radius asin(r/|c|)
  Eigen::Vector3d rgb;     // albedo (linear)
  double inv_r = 0;
  Box box;
};

// The board, in the pattern frame as seen from this camera.
struct Board {
  bool present = false;
  Eigen::Matrix3d R_pattern_cam;
  Eigen::Vector3d o;  // camera centre in the pattern frame
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  // board rectangle
  bool circles = true;
  // The camera is behind the board (on the +z side of the pattern frame, away from the printed face
  // CalibrationPattern::PrintedFaceNormal): it sees the blank back of the board, no print.
  bool back = false;
  double r = 0, r2 = 0;  // circle radius
  double s = 0;          // chessboard square side
  double sq_x_max = 0, sq_y_max = 0;  // chessboard squares span [−s, sq_x_max] × [−s, sq_y_max]
  // Spatial hash of the circle centres: cells of side `cell` from (x_min, y_min).
  double cell = 1;
  int cells_x = 0, cells_y = 0;
  std::vector<int> cell_start;  // CSR: circles of cell k are cell_items[cell_start[k] .. cell_start[k+1])
  std::vector<int> cell_items;
  std::vector<Eigen::Vector2d> centres;
  Eigen::Vector3d board_rgb, print_rgb;
  Box box;

  // Plane point of bearing b; false when the ray does not reach the plane in front of the camera.
  bool Hit(const Eigen::Vector3d& b, double* x, double* y, double* t) const {
    const Eigen::Vector3d d = R_pattern_cam * b;
    if (!(std::abs(d.z()) > 1e-300)) return false;
    const double tt = -o.z() / d.z();
    if (!(tt > 0)) return false;
    *x = o.x() + tt * d.x();
    *y = o.y() + tt * d.y();
    *t = tt;
    return true;
  }
  bool InBoard(double x, double y) const { return x >= x_min && x <= x_max && y >= y_min && y <= y_max; }
  void CellRange(double lo, double hi, double origin, int n, int* a, int* b) const {
    *a = std::max(0, static_cast<int>(std::floor((lo - origin) / cell)));
    *b = std::min(n - 1, static_cast<int>(std::floor((hi - origin) / cell)));
  }
  bool Printed(double x, double y) const {
    if (back) return false;
    if (circles) {
      int ia, ib, ja, jb;
      CellRange(x - r, x + r, x_min, cells_x, &ia, &ib);
      CellRange(y - r, y + r, y_min, cells_y, &ja, &jb);
      for (int j = ja; j <= jb; ++j) {
        for (int i = ia; i <= ib; ++i) {
          const int k = j * cells_x + i;
          for (int n = cell_start[k]; n < cell_start[k + 1]; ++n) {
            const Eigen::Vector2d& c = centres[cell_items[n]];
            if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) <= r2) return true;
          }
        }
      }
      return false;
    }
    if (x < -s || x >= sq_x_max || y < -s || y >= sq_y_max) return false;
    return ((static_cast<long>(std::floor(x / s)) + static_cast<long>(std::floor(y / s))) & 1) == 0;
  }
};

struct Scene {
  Board board;
  std::vector<Sphere> spheres;
  Eigen::Vector3d light_cam;
  double ambient = 0, diffuse = 0;

  // Linear RGB seen along unit bearing b (camera frame); `background` when nothing is hit.
  Eigen::Vector3d Shade(const Eigen::Vector3d& b, const Eigen::Vector3d& background) const {
    double best_t = kInf;
    Eigen::Vector3d rgb = background;
    double x, y, t;
    if (board.present && board.Hit(b, &x, &y, &t) && board.InBoard(x, y)) {
      best_t = t;
      rgb = board.Printed(x, y) ? board.print_rgb : board.board_rgb;
    }
    for (const Sphere& s : spheres) {
      const double proj = b.dot(s.c);
      const double disc = proj * proj - (s.c2 - s.r2);
      if (disc < 0) continue;
      const double th = proj - std::sqrt(disc);
      if (!(th > 0) || th >= best_t) continue;
      best_t = th;
      const Eigen::Vector3d n = (th * b - s.c) * s.inv_r;
      rgb = s.rgb * (ambient + diffuse * std::max(0.0, n.dot(light_cam)));
    }
    return rgb;
  }
};

// What a pixel's corners say about one primitive.
enum class Cover { kOut, kIn, kEdge };

Box FullImage(int w, int h) { return Box{0, 0, w - 1, h - 1}; }

// Bounding box of projected camera-frame points, grown by the margin and clipped; the whole image when a point
// fails to project (outline partly outside the model's domain); empty when all fail.
Box BoxOfOutline(const CameraIntrinsics& camera, const std::vector<Eigen::Vector3d>& points_cam) {
  double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
  int failed = 0;
  for (const Eigen::Vector3d& p : points_cam) {
    const auto uv = Project(camera, p);
    if (!uv) {
      ++failed;
      continue;
    }
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  if (failed == static_cast<int>(points_cam.size())) return Box{};
  if (failed > 0) return FullImage(camera.width, camera.height);
  Box box;
  box.x0 = std::max(0, static_cast<int>(std::floor(u0)) - kBoxMarginPx);
  box.y0 = std::max(0, static_cast<int>(std::floor(v0)) - kBoxMarginPx);
  box.x1 = std::min(camera.width - 1, static_cast<int>(std::ceil(u1)) + kBoxMarginPx);
  box.y1 = std::min(camera.height - 1, static_cast<int>(std::ceil(v1)) + kBoxMarginPx);
  return box;
}

Board MakeBoard(const CameraIntrinsics& camera, const Rigid3d& T_cam_world, const PatternView& view) {
  const CalibrationPattern& p = view.pattern;
  if (p.rows < 1 || p.cols < 1 || !(p.spacing_m > 0)) {
    throw std::invalid_argument("RenderWitnessFrame: pattern needs rows, cols >= 1 and spacing_m > 0");
  }
  Board board;
  board.present = true;
  const Rigid3d T_pattern_cam = (T_cam_world * view.T_world_pattern).Inverse();
  board.R_pattern_cam = T_pattern_cam.rotation.toRotationMatrix();
  board.o = T_pattern_cam.translation;
  board.back = board.o.dot(CalibrationPattern::PrintedFaceNormal()) <= 0.0;
  board.board_rgb = view.board_rgb_linear;
  board.print_rgb = view.print_rgb_linear;
  const std::vector<Eigen::Vector3d> points = p.ObjectPoints();
  double px0 = kInf, px1 = -kInf, py0 = kInf, py1 = -kInf;
  for (const Eigen::Vector3d& q : points) {
    px0 = std::min(px0, q.x());
    px1 = std::max(px1, q.x());
    py0 = std::min(py0, q.y());
    py1 = std::max(py1, q.y());
  }
  board.circles = p.kind == PatternKind::kAsymmetricCircles;
  double reach;  // how far the print extends beyond the extreme points
  if (board.circles) {
    if (!(p.circle_diameter_m > 0)) throw std::invalid_argument("RenderWitnessFrame: circle_diameter_m must be > 0");
    board.r = 0.5 * p.circle_diameter_m;
    board.r2 = board.r * board.r;
    reach = board.r;
  } else {
    board.s = p.spacing_m;
    board.sq_x_max = (px1 - px0) + p.spacing_m;  // points start at 0
    board.sq_y_max = (py1 - py0) + p.spacing_m;
    reach = p.spacing_m;
  }
  const double m = reach + std::max(0.0, view.board_margin_m);
  board.x_min = px0 - m;
  board.x_max = px1 + m;
  board.y_min = py0 - m;
  board.y_max = py1 + m;
  if (board.circles) {
    board.cell = std::max(2.0 * board.r, p.spacing_m);
    board.cells_x = static_cast<int>(std::floor((board.x_max - board.x_min) / board.cell)) + 1;
    board.cells_y = static_cast<int>(std::floor((board.y_max - board.y_min) / board.cell)) + 1;
    std::vector<int> cell_of(points.size());
    board.cell_start.assign(static_cast<size_t>(board.cells_x) * board.cells_y + 1, 0);
    for (size_t n = 0; n < points.size(); ++n) {
      const int i = static_cast<int>(std::floor((points[n].x() - board.x_min) / board.cell));
      const int j = static_cast<int>(std::floor((points[n].y() - board.y_min) / board.cell));
      cell_of[n] = j * board.cells_x + i;
      ++board.cell_start[cell_of[n] + 1];
      board.centres.emplace_back(points[n].x(), points[n].y());
    }
    for (size_t k = 1; k < board.cell_start.size(); ++k) board.cell_start[k] += board.cell_start[k - 1];
    board.cell_items.resize(points.size());
    std::vector<int> fill(board.cell_start.begin(), board.cell_start.end() - 1);
    for (size_t n = 0; n < points.size(); ++n) board.cell_items[fill[cell_of[n]]++] = static_cast<int>(n);
  }
  // Outline of the board in the camera frame.
  const Rigid3d T_cam_pattern = T_pattern_cam.Inverse();
  std::vector<Eigen::Vector3d> outline;
  const double xs[2] = {board.x_min, board.x_max}, ys[2] = {board.y_min, board.y_max};
  for (int k = 0; k < kOutlineSamples; ++k) {
    const double f = static_cast<double>(k) / kOutlineSamples;
    const double x = xs[0] + f * (xs[1] - xs[0]), y = ys[0] + f * (ys[1] - ys[0]);
    outline.push_back(T_cam_pattern * Eigen::Vector3d(x, ys[0], 0));
    outline.push_back(T_cam_pattern * Eigen::Vector3d(x, ys[1], 0));
    outline.push_back(T_cam_pattern * Eigen::Vector3d(xs[0], y, 0));
    outline.push_back(T_cam_pattern * Eigen::Vector3d(xs[1], y, 0));
  }
  outline.push_back(T_cam_pattern * Eigen::Vector3d(xs[1], ys[1], 0));
  board.box = BoxOfOutline(camera, outline);
  return board;
}

// The four corners' images in the board plane → coverage of the board rectangle and of the print.
struct BoardCover {
  Cover board = Cover::kOut;
  Cover print = Cover::kOut;
  // When print is kEdge and the board kIn: the discs whose outline crosses the pixel (the only ones its
  // samples need to test), complete unless more than kMaxCandidates (then Printed() is used).
  static constexpr int kMaxCandidates = 4;
  int candidates[kMaxCandidates] = {0, 0, 0, 0};
  int num_candidates = 0;
  bool candidates_complete = false;
};

// A pixel corner: its bearing and where that ray meets the board plane.
struct Corner {
  Eigen::Vector3d b;
  bool valid = false;  // inside the model's domain
  bool hit = false;    // reaches the board plane in front of the camera
  double x = 0, y = 0;  // the plane point (pattern frame) when hit
};

BoardCover ClassifyBoard(const Board& board, const std::array<const Corner*, 4>& corners) {
  BoardCover out;
  double xs[4], ys[4];
  int hits = 0;
  for (int k = 0; k < 4; ++k) {
    xs[k] = corners[k]->x;
    ys[k] = corners[k]->y;
    hits += corners[k]->hit;
  }
  if (hits == 0) return out;  // the whole pixel looks away from the plane (a convex set of directions)
  if (hits < 4) {
    out.board = Cover::kEdge;
    return out;
  }
  double x0 = std::min({xs[0], xs[1], xs[2], xs[3]}), x1 = std::max({xs[0], xs[1], xs[2], xs[3]});
  double y0 = std::min({ys[0], ys[1], ys[2], ys[3]}), y1 = std::max({ys[0], ys[1], ys[2], ys[3]});
  const double grow = kFootprintGrowth * std::max(x1 - x0, y1 - y0) + 1e-12;
  x0 -= grow, x1 += grow, y0 -= grow, y1 += grow;
  if (x1 < board.x_min || x0 > board.x_max || y1 < board.y_min || y0 > board.y_max) return out;
  if (!(x0 >= board.x_min && x1 <= board.x_max && y0 >= board.y_min && y1 <= board.y_max)) {
    out.board = Cover::kEdge;
    return out;
  }
  out.board = Cover::kIn;
  if (board.back) return out;  // blank back: print kOut
  if (!board.circles) {
    if (x1 < -board.s || x0 >= board.sq_x_max || y1 < -board.s || y0 >= board.sq_y_max) return out;
    const bool one_square = std::floor(x0 / board.s) == std::floor(x1 / board.s) &&
                            std::floor(y0 / board.s) == std::floor(y1 / board.s) && x0 >= -board.s &&
                            x1 < board.sq_x_max && y0 >= -board.s && y1 < board.sq_y_max;
    out.print = one_square ? (board.Printed(0.5 * (x0 + x1), 0.5 * (y0 + y1)) ? Cover::kIn : Cover::kOut)
                           : Cover::kEdge;
    return out;
  }
  int ia, ib, ja, jb;
  board.CellRange(x0 - board.r, x1 + board.r, board.x_min, board.cells_x, &ia, &ib);
  board.CellRange(y0 - board.r, y1 + board.r, board.y_min, board.cells_y, &ja, &jb);
  // Disc shrunk by the growth: all corners inside it ⇒ the (grown) footprint inside the disc (both convex).
  const double r_in = std::max(0.0, board.r - grow);
  // The footprint as the convex quad TL, TR, BR, BL (corners come as TL, TR, BL, BR).
  const double qx[4] = {xs[0], xs[1], xs[3], xs[2]}, qy[4] = {ys[0], ys[1], ys[3], ys[2]};
  out.candidates_complete = true;
  for (int j = ja; j <= jb; ++j) {
    for (int i = ia; i <= ib; ++i) {
      const int k = j * board.cells_x + i;
      for (int n = board.cell_start[k]; n < board.cell_start[k + 1]; ++n) {
        const int circle = board.cell_items[n];
        const Eigen::Vector2d& c = board.centres[circle];
        // Distance from the centre to the footprint box: beyond r, this disc misses the pixel.
        const double dx = std::max({x0 - c.x(), 0.0, c.x() - x1});
        const double dy = std::max({y0 - c.y(), 0.0, c.y() - y1});
        if (dx * dx + dy * dy > board.r2) continue;
        bool all_in = true;
        for (int q = 0; q < 4 && all_in; ++q) {
          all_in = (xs[q] - c.x()) * (xs[q] - c.x()) + (ys[q] - c.y()) * (ys[q] - c.y()) <= r_in * r_in;
        }
        if (all_in) {
          if (out.print != Cover::kEdge) out.print = Cover::kIn;  // discs do not overlap
          continue;
        }
        // Does the disc reach the quad? Its centre inside, or within r (+ growth) of a side.
        bool inside = true;
        double d2_min = std::numeric_limits<double>::infinity();
        double orientation = 0;
        for (int q = 0; q < 4; ++q) {
          const double ax = qx[q], ay = qy[q], bx = qx[(q + 1) % 4], by = qy[(q + 1) % 4];
          const double ex = bx - ax, ey = by - ay, px = c.x() - ax, py = c.y() - ay;
          const double cross = ex * py - ey * px;
          if (q == 0) orientation = cross;
          if (cross * orientation < 0) inside = false;
          const double len2 = ex * ex + ey * ey;
          const double t = len2 > 0 ? std::clamp((px * ex + py * ey) / len2, 0.0, 1.0) : 0.0;
          const double fx = px - t * ex, fy = py - t * ey;
          d2_min = std::min(d2_min, fx * fx + fy * fy);
        }
        const double reach = board.r + grow;
        if (!inside && d2_min > reach * reach) continue;
        out.print = Cover::kEdge;
        if (out.num_candidates < BoardCover::kMaxCandidates) {
          out.candidates[out.num_candidates++] = circle;
        } else {
          out.candidates_complete = false;
        }
      }
    }
  }
  return out;
}

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// `centre` is the pixel's central bearing, `rho` the largest angle from it to a corner.
Cover ClassifySphere(const Sphere& s, const std::array<const Corner*, 4>& corners, const Eigen::Vector3d& centre,
                     double rho) {
  const double grow = kFootprintGrowth * rho + 1e-15;
  const double d = Angle(centre, s.axis);
  if (d > s.alpha + rho + grow) return Cover::kOut;
  const double cos_in = std::cos(std::max(0.0, s.alpha - grow));
  for (const Corner* c : corners) {
    if (c->b.dot(s.axis) < cos_in) return Cover::kEdge;
  }
  return Cover::kIn;
}

// Value noise in [−1, 1] on a lattice of unit cells: smooth (C¹) interpolation of hashed lattice values.
double LatticeValue(int64_t i, int64_t j, uint64_t seed) {
  uint64_t h = seed ^ (static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ull) ^ (static_cast<uint64_t>(j) * 0xC2B2AE3D27D4EB4Full);
  h = SplitMix64(&h);
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
}

double ValueNoise(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t i = static_cast<int64_t>(fx), j = static_cast<int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const double a = LatticeValue(i, j, seed), b = LatticeValue(i + 1, j, seed);
  const double c = LatticeValue(i, j + 1, seed), d = LatticeValue(i + 1, j + 1, seed);
  return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
}

// Background, linear BGR float, full resolution: evaluated on a coarse grid whose node i sits at the pixel
// position cv::resize(INTER_LINEAR) maps it to, then upsampled.
void RenderBackground(int width, int height, const WitnessBackground& bg, cv::Mat* full) {
  const int cw = std::max(2, (width + kBackgroundGridPx - 1) / kBackgroundGridPx);
  const int ch = std::max(2, (height + kBackgroundGridPx - 1) / kBackgroundGridPx);
  cv::Mat coarse(ch, cw, CV_32FC3);
  const double scale = std::max(1.0, bg.texture_scale_px);
  for (int j = 0; j < ch; ++j) {
    const double v = (j + 0.5) * height / ch - 0.5;
    const double grad = 1.0 + bg.gradient * (v / height - 0.5);
    cv::Vec3f* row = coarse.ptr<cv::Vec3f>(j);
    for (int i = 0; i < cw; ++i) {
      const double u = (i + 0.5) * width / cw - 0.5;
      const double n = 0.5 * ValueNoise(u / (4 * scale), v / (4 * scale), bg.texture_seed) +
                       0.3 * ValueNoise(u / (2 * scale), v / (2 * scale), bg.texture_seed + 1) +
                       0.2 * ValueNoise(u / scale, v / scale, bg.texture_seed + 2);
      const double grey = std::max(0.0, bg.level * grad * (1.0 + bg.texture * n));
      // A faint warm tint (saturation ~5 %), well below any marker colour class.
      row[i] = cv::Vec3f(static_cast<float>(0.95 * grey), static_cast<float>(0.99 * grey), static_cast<float>(grey));
    }
  }
  cv::resize(coarse, *full, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
}

inline cv::Vec3f ToBgr(const Eigen::Vector3d& rgb) {
  return cv::Vec3f(static_cast<float>(rgb.z()), static_cast<float>(rgb.y()), static_cast<float>(rgb.x()));
}
inline Eigen::Vector3d FromBgr(const cv::Vec3f& bgr) { return Eigen::Vector3d(bgr[2], bgr[1], bgr[0]); }

// Linear value v ∈ [0, 1] → DN = round(255·encode(v)): thresholds encode⁻¹((k + ½)/255) with a bucket table,
// exact (no interpolation error) and a few comparisons per value.
struct DnQuantiser {
  static constexpr int kBuckets = 1 << 16;
  std::array<double, 255> thresholds;
  std::vector<uint8_t> bucket_dn;
  explicit DnQuantiser(bool srgb) : bucket_dn(kBuckets) {
    for (int k = 0; k < 255; ++k) thresholds[k] = srgb ? SrgbDecode((k + 0.5) / 255) : (k + 0.5) / 255;
    int dn = 0;
    for (int b = 0; b < kBuckets; ++b) {
      while (dn < 255 && static_cast<double>(b) / kBuckets >= thresholds[dn]) ++dn;
      bucket_dn[b] = static_cast<uint8_t>(dn);
    }
  }
  uint8_t Dn(float v) const {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    int dn = bucket_dn[static_cast<int>(v * kBuckets)];
    while (dn < 255 && v >= thresholds[dn]) ++dn;
    return static_cast<uint8_t>(dn);
  }
};

// Linear float BGR → 8-bit with encoding and noise; row y draws from stream y.
void Encode(const cv::Mat& linear, bool srgb, const SensorNoise& noise, uint64_t seed, cv::Mat* out) {
  *out = cv::Mat(linear.rows, linear.cols, CV_8UC3);
  if (noise.IsZero()) {
    static const DnQuantiser srgb_q(true), linear_q(false);
    const DnQuantiser& q = srgb ? srgb_q : linear_q;
    cv::parallel_for_(cv::Range(0, linear.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        const float* in = linear.ptr<float>(y);
        uint8_t* dst = out->ptr<uint8_t>(y);
        for (int k = 0; k < linear.cols * 3; ++k) dst[k] = q.Dn(in[k]);
      }
    });
    return;
  }
  // With noise: the encoded value (interpolated table, < 1e-4 DN off) + noise, then rounded.
  constexpr int kLutSize = 1 << 16;
  static const std::vector<float> srgb_lut = [] {
    std::vector<float> lut(kLutSize + 2);
    for (int i = 0; i <= kLutSize; ++i) lut[i] = static_cast<float>(255.0 * SrgbEncode(static_cast<double>(i) / kLutSize));
    lut[kLutSize + 1] = lut[kLutSize];
    return lut;
  }();
  const bool constant_sigma = noise.shot_gain == 0.0;
  cv::parallel_for_(cv::Range(0, linear.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* in = linear.ptr<float>(y);
      uint8_t* dst = out->ptr<uint8_t>(y);
      Rng rng = Rng::ForStream(seed, static_cast<uint64_t>(y));
      const int n = linear.cols * 3;
      for (int k = 0; k < n; ++k) {
        const float v = std::clamp(in[k], 0.0f, 1.0f);
        double dn;
        if (srgb) {
          const float f = v * kLutSize;
          const int i = static_cast<int>(f);
          dn = srgb_lut[i] + (f - i) * (srgb_lut[i + 1] - srgb_lut[i]);
        } else {
          dn = 255.0 * v;
        }
        dn += (constant_sigma ? noise.read_sigma : noise.Sigma(dn)) * rng.Normal();
        dst[k] = dn <= 0 ? 0 : dn >= 254.5 ? 255 : static_cast<uint8_t>(dn + 0.5);
      }
    }
  });
}

}  // namespace

cv::Mat RenderWitnessFrame(const PixelRayMap& ray_map, const Rigid3d& T_world_cam, const WitnessSceneView& scene_view,
                           const SensorNoise& noise, uint64_t seed, const WitnessRenderOptions& options) {
  const CameraIntrinsics& camera = ray_map.camera();
  if (options.supersampling < 1) {
    throw std::invalid_argument("RenderWitnessFrame: supersampling must be >= 1, got " +
                                std::to_string(options.supersampling));
  }
  const int width = camera.width, height = camera.height;
  const Rigid3d T_cam_world = T_world_cam.Inverse();
  const Eigen::Matrix3d R_cam_world = T_cam_world.rotation.toRotationMatrix();

  Scene scene;
  if (scene_view.pattern) scene.board = MakeBoard(camera, T_cam_world, *scene_view.pattern);
  scene.light_cam = (R_cam_world * scene_view.light_direction_world).normalized();
  scene.ambient = scene_view.ambient;
  scene.diffuse = scene_view.diffuse;
  for (const MarkerView& m : scene_view.markers) {
    Sphere s;
    s.c = T_cam_world * m.center_world;
    const double r = 0.5 * m.diameter_m;
    s.c2 = s.c.squaredNorm();
    s.r2 = r * r;
    if (!(r > 0) || s.c2 <= s.r2) continue;  // degenerate, or the camera inside the sphere: not drawn
    s.inv_r = 1.0 / r;
    const double dist = std::sqrt(s.c2);
    s.axis = s.c / dist;
    s.alpha = std::asin(r / dist);
    s.rgb = m.rgb_linear;
    // Silhouette cone, slightly widened, for the bounding box.
    const Eigen::Vector3d e1 = s.axis.unitOrthogonal(), e2 = s.axis.cross(e1);
    const double a = std::min(0.5 * std::numbers::pi, 1.02 * s.alpha + 1e-4);
    std::vector<Eigen::Vector3d> outline;
    for (int k = 0; k < kOutlineSamples; ++k) {
      const double phi = 2 * std::numbers::pi * k / kOutlineSamples;
      outline.push_back(std::cos(a) * s.axis + std::sin(a) * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
    s.box = BoxOfOutline(camera, outline);
    if (!s.box.Empty()) scene.spheres.push_back(s);
  }

  // The linear frame: a per-thread buffer kept between calls (25 MB at 1080p), so that repeated renders do not
  // pay for allocating and first-touching it.
  // (A reference, so the worker threads below see this thread's buffer, not their own thread_local.)
  thread_local cv::Mat scratch;
  cv::Mat& linear = scratch;
  RenderBackground(width, height, scene_view.background, &linear);

  // Rows × x-intervals to trace: the union of the primitives' boxes.
  std::vector<Box> boxes;
  if (scene.board.present && !scene.board.box.Empty()) boxes.push_back(scene.board.box);
  for (const Sphere& s : scene.spheres) boxes.push_back(s.box);
  const int n = options.supersampling;
  const bool exact = options.exact_unproject;

  const bool direct_nodes = !exact && ray_map.step() == 1;
  auto fill_corner = [&](int cx, int cy, Corner* c) {  // the corner at pixel position (cx − 0.5, cy − 0.5)
    if (direct_nodes && cx >= 0 && cx < ray_map.nodes_x() && cy >= 0 && cy < ray_map.nodes_y()) {
      c->valid = ray_map.Node(cx, cy, &c->b);
    } else if (exact) {
      c->valid = Unproject(camera, Eigen::Vector2d(cx - 0.5, cy - 0.5), &c->b).ok();
    } else {
      c->valid = ray_map.Bearing(cx - 0.5, cy - 0.5, &c->b);
    }
    double t;
    c->hit = c->valid && scene.board.present && scene.board.Hit(c->b, &c->x, &c->y, &t);
  };

  // What the primitives whose boxes meet the pixel rectangle [qx0, qx1] × [qy0, qy1] do inside the quad of
  // corners c (TL, TR, BL, BR): a pixel, or a whole tile of pixels.
  struct QuadClass {
    bool valid = false;  // every corner inside the model's domain
    BoardCover board;
    bool sphere_in = false, sphere_edge = false;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // the quad's central bearing (when a sphere was tested)
    bool Edge() const {
      return !valid || sphere_edge || board.board == Cover::kEdge || board.print == Cover::kEdge;
    }
  };
  auto overlaps = [](const Box& b, int qx0, int qy0, int qx1, int qy1) {
    return qx1 >= b.x0 && qx0 <= b.x1 && qy1 >= b.y0 && qy0 <= b.y1;
  };
  auto classify = [&](const std::array<const Corner*, 4>& c, int qx0, int qy0, int qx1, int qy1) {
    QuadClass q;
    q.valid = c[0]->valid && c[1]->valid && c[2]->valid && c[3]->valid;
    if (!q.valid) return q;
    if (scene.board.present && overlaps(scene.board.box, qx0, qy0, qx1, qy1)) q.board = ClassifyBoard(scene.board, c);
    double rho = -1;
    for (const Sphere& s : scene.spheres) {
      if (!overlaps(s.box, qx0, qy0, qx1, qy1)) continue;
      if (rho < 0) {
        q.centre = (c[0]->b + c[1]->b + c[2]->b + c[3]->b).normalized();
        rho = 0;
        for (const Corner* k : c) rho = std::max(rho, Angle(q.centre, k->b));
      }
      const Cover cover = ClassifySphere(s, c, q.centre, rho);
      q.sphere_edge = q.sphere_edge || cover == Cover::kEdge;
      q.sphere_in = q.sphere_in || cover == Cover::kIn;
    }
    return q;
  };

  // One pixel from its four corners.
  auto render_pixel = [&](int x, int y, const std::array<const Corner*, 4>& corners, cv::Vec3f* out) {
    const QuadClass q = classify(corners, x, y, x, y);
    if (!q.Edge()) {
      // One primitive (or none) covers the whole pixel.
      if (q.sphere_in) {
        Eigen::Vector3d b = q.centre;
        if (exact && !Unproject(camera, Eigen::Vector2d(x, y), &b).ok()) b = q.centre;
        *out = ToBgr(scene.Shade(b, FromBgr(*out)));
      } else if (q.board.board == Cover::kIn) {
        *out = ToBgr(q.board.print == Cover::kIn ? scene.board.print_rgb : scene.board.board_rgb);
      }
      return;
    }
    const Eigen::Vector3d &b00 = corners[0]->b, &b10 = corners[1]->b, &b01 = corners[2]->b, &b11 = corners[3]->b;
    if (!exact && q.valid && !q.sphere_in && !q.sphere_edge && q.board.board == Cover::kIn &&
        (q.board.candidates_complete || !scene.board.circles)) {
      // Only disc (or square) outlines cross this pixel, all on the board: test just those per sample.
      const Board& bd = scene.board;
      int printed = 0;
      for (int sy = 0; sy < n; ++sy) {
        const double fy = (sy + 0.5) / n;
        for (int sx = 0; sx < n; ++sx) {
          const double fx = (sx + 0.5) / n;
          const Eigen::Vector3d b = (1 - fy) * ((1 - fx) * b00 + fx * b10) + fy * ((1 - fx) * b01 + fx * b11);
          double px, py, t;
          if (!bd.Hit(b, &px, &py, &t)) continue;  // cannot happen: all corners hit (a convex set)
          if (!bd.circles) {
            printed += bd.Printed(px, py);
            continue;
          }
          for (int k = 0; k < q.board.num_candidates; ++k) {
            const Eigen::Vector2d& c = bd.centres[q.board.candidates[k]];
            if ((px - c.x()) * (px - c.x()) + (py - c.y()) * (py - c.y()) <= bd.r2) {
              ++printed;
              break;
            }
          }
        }
      }
      const double f = static_cast<double>(printed) / (n * n);
      *out = ToBgr(f * bd.print_rgb + (1 - f) * bd.board_rgb);
      return;
    }
    const Eigen::Vector3d background = FromBgr(*out);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int sy = 0; sy < n; ++sy) {
      const double fy = (sy + 0.5) / n;
      for (int sx = 0; sx < n; ++sx) {
        const double fx = (sx + 0.5) / n;
        Eigen::Vector3d b;
        if (exact || !q.valid) {
          if (!Unproject(camera, Eigen::Vector2d(x - 0.5 + fx, y - 0.5 + fy), &b).ok()) {
            sum += background;
            continue;
          }
        } else {
          b = (1 - fy) * ((1 - fx) * b00 + fx * b10) + fy * ((1 - fx) * b01 + fx * b11);
          b.normalize();
        }
        sum += scene.Shade(b, background);
      }
    }
    *out = ToBgr(sum / (n * n));
  };

  // Tiles of kTile × kTile pixels: a tile that no outline crosses is filled at once (its footprint, grown by
  // kFootprintGrowth, is classified like a pixel's: the lens bends a tile's sides by < 0.01 px); the others
  // go pixel by pixel.
  constexpr int kTile = 8;
  const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
  cv::parallel_for_(cv::Range(0, tiles_y), [&](const cv::Range& tile_rows) {
    std::vector<Corner> grid((kTile + 1) * (kTile + 1));
    for (int ty = tile_rows.start; ty < tile_rows.end; ++ty) {
      const int y0 = ty * kTile, y1 = std::min(y0 + kTile, height) - 1;
      for (int tx = 0; tx < tiles_x; ++tx) {
        const int x0 = tx * kTile, x1 = std::min(x0 + kTile, width) - 1;
        bool touched = false;
        for (const Box& b : boxes) touched = touched || overlaps(b, x0, y0, x1, y1);
        if (!touched) continue;  // background only
        Corner tc[4];
        fill_corner(x0, y0, &tc[0]);
        fill_corner(x1 + 1, y0, &tc[1]);
        fill_corner(x0, y1 + 1, &tc[2]);
        fill_corner(x1 + 1, y1 + 1, &tc[3]);
        const QuadClass tq = classify({&tc[0], &tc[1], &tc[2], &tc[3]}, x0, y0, x1, y1);
        if (!tq.Edge() && !tq.sphere_in) {
          if (tq.board.board == Cover::kIn) {
            const cv::Vec3f c = ToBgr(tq.board.print == Cover::kIn ? scene.board.print_rgb : scene.board.board_rgb);
            for (int y = y0; y <= y1; ++y) std::fill(linear.ptr<cv::Vec3f>(y) + x0, linear.ptr<cv::Vec3f>(y) + x1 + 1, c);
          }
          continue;
        }
        const int gw = x1 - x0 + 2;
        for (int j = 0; j <= y1 - y0 + 1; ++j) {
          for (int i = 0; i < gw; ++i) fill_corner(x0 + i, y0 + j, &grid[j * gw + i]);
        }
        for (int y = y0; y <= y1; ++y) {
          cv::Vec3f* row = linear.ptr<cv::Vec3f>(y);
          const int j = y - y0;
          for (int x = x0; x <= x1; ++x) {
            const int i = x - x0;
            render_pixel(x, y,
                         {&grid[j * gw + i], &grid[j * gw + i + 1], &grid[(j + 1) * gw + i], &grid[(j + 1) * gw + i + 1]},
                         &row[x]);
          }
        }
      }
    }
  });

  cv::Mat out;
  Encode(linear, options.srgb_output, noise, seed, &out);
  return out;
}

cv::Mat RenderWitnessFrame(const CameraIntrinsics& camera, const Rigid3d& T_world_cam, const WitnessSceneView& scene,
                           const SensorNoise& noise, uint64_t seed, const WitnessRenderOptions& options) {
  std::string why;
  if (!ValidateIntrinsics(camera, &why)) throw std::invalid_argument("RenderWitnessFrame: " + why);
  return RenderWitnessFrame(*CachedPixelRayMap(camera), T_world_cam, scene, noise, seed, options);
}

}  // namespace lightcap::sim
