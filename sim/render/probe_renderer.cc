// Fisheye HDR probe rendering: exact lamp silhouettes with normalised blob sums, interpolated environment.
#include "sim/render/probe_renderer.h"

#include "sim/render/fisheye_inverse.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace lightcap::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFootprintGrowth = 0.02;  // as in the witness renderer: pixel footprints grown by 2 %
constexpr int kConeRings = 8;
constexpr int kConeAzimuths = 64;
constexpr int kBoxMarginPx = 2;

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// Radiance of the gradient environment along world direction d (unit), R G B.
Eigen::Vector3d GradientRadiance(const ProbeEnvironment& env, const Eigen::Vector3d& d) {
  const double e = std::asin(std::clamp(d.z(), -1.0, 1.0));
  const Eigen::Vector3d sky = env.horizon_rgb + (env.zenith_rgb - env.horizon_rgb) * std::max(0.0, std::sin(e));
  const double blend_half = 1.0 * kPi / 180.0;
  double t = std::clamp((e + blend_half) / (2 * blend_half), 0.0, 1.0);
  t = t * t * (3 - 2 * t);
  const Eigen::Vector3d base = env.floor_rgb * (1 - t) + sky * t;
  const double a = std::atan2(d.y(), d.x());
  return base * (1.0 + env.wall_variation * std::cos(a));
}

// Bilinear panorama lookup (BGR float), wrapping in azimuth, clamped in elevation.
cv::Vec3f SamplePanorama(const cv::Mat& pano, const Eigen::Vector3d& d) {
  const Eigen::Vector2d cr = PanoramaPixelOfDirection(d, pano.cols, pano.rows);
  const double c = cr.x(), r = std::clamp(cr.y(), 0.0, pano.rows - 1.0);
  const double c0f = std::floor(c), r0f = std::floor(r);
  const double fc = c - c0f, fr = r - r0f;
  int c0 = static_cast<int>(c0f) % pano.cols;
  if (c0 < 0) c0 += pano.cols;
  const int c1 = (c0 + 1) % pano.cols;
  const int r0 = static_cast<int>(r0f), r1 = std::min(r0 + 1, pano.rows - 1);
  const cv::Vec3f* row0 = pano.ptr<cv::Vec3f>(r0);
  const cv::Vec3f* row1 = pano.ptr<cv::Vec3f>(r1);
  const float wc = static_cast<float>(fc), wr = static_cast<float>(fr);
  return (row0[c0] * (1 - wc) + row0[c1] * wc) * (1 - wr) + (row1[c0] * (1 - wc) + row1[c1] * wc) * wr;
}

// The probe camera with its limits computed once; bearings through KannalaBrandtInverse (fisheye_inverse.h).
struct Fisheye {
  const CameraIntrinsics* camera;
  const double* p;
  KannalaBrandtInverse inverse;
  double theta_model;   // Unproject's limit: min(MaxValidTheta, π − 1e-4)
  double thetad_field;  // θd at the image circle
  bool InCircle(double u, double v) const {
    const double mx = (u - p[2]) / p[0], my = (v - p[3]) / p[1];
    return mx * mx + my * my < thetad_field * thetad_field;
  }
  // The pixels x of row v inside the image circle: [*xa, *xb] (empty when xa > xb), exactly where InCircle holds.
  void CircleSpan(int v, int width, int* xa, int* xb) const {
    const double my = (v - p[3]) / p[1];
    const double lim2 = thetad_field * thetad_field - my * my;
    if (!(lim2 > 0)) {
      *xa = 0, *xb = -1;
      return;
    }
    const double half = p[0] * std::sqrt(lim2);
    int a = std::max(0, static_cast<int>(std::ceil(p[2] - half)));
    int b = std::min(width - 1, static_cast<int>(std::floor(p[2] + half)));
    while (a > 0 && InCircle(a - 1, v)) --a;
    while (a <= b && !InCircle(a, v)) ++a;
    while (b < width - 1 && InCircle(b + 1, v)) ++b;
    while (b >= a && !InCircle(b, v)) --b;
    *xa = a, *xb = b;
  }
  bool Bearing(double u, double v, Eigen::Vector3d* b) const { return inverse.Bearing(u, v, b); }
};

// Environment over the image: radiance (gradient) or world bearings (panorama) on a node grid, interpolated.
void RenderEnvironment(const Fisheye& fe, const Eigen::Matrix3d& R_world_cam, const ProbeEnvironment& env, int step,
                       cv::Mat* image) {
  const int w = image->cols, h = image->rows;
  const int nx = (w - 1 + step - 1) / step + 1 + 1, ny = (h - 1 + step - 1) / step + 1 + 1;
  const bool pano = env.panorama != nullptr;
  const bool black = !pano && env.zenith_rgb.isZero() && env.horizon_rgb.isZero() && env.floor_rgb.isZero();
  std::vector<Eigen::Vector3f> nodes(static_cast<size_t>(nx) * ny);  // BGR radiance, or world bearing
  if (!black) {
    cv::parallel_for_(cv::Range(0, ny), [&](const cv::Range& rows) {
      for (int j = rows.start; j < rows.end; ++j) {
        for (int i = 0; i < nx; ++i) {
          double mx = (i * step - fe.p[2]) / fe.p[0], my = (j * step - fe.p[3]) / fe.p[1];
          const double td = std::hypot(mx, my);
          const double td_max = (1 - 1e-6) * std::min(fe.thetad_field, fe.inverse.thetad_max());
          if (td > td_max) mx *= td_max / td, my *= td_max / td;  // beyond the circle: its edge, same azimuth
          Eigen::Vector3d b;
          Eigen::Vector3f value = Eigen::Vector3f::Zero();
          if (fe.Bearing(fe.p[2] + fe.p[0] * mx, fe.p[3] + fe.p[1] * my, &b)) {
            const Eigen::Vector3d d = R_world_cam * b;
            if (pano) {
              value = d.cast<float>();
            } else {
              const Eigen::Vector3d rgb = GradientRadiance(env, d);
              value = Eigen::Vector3f(static_cast<float>(rgb.z()), static_cast<float>(rgb.y()), static_cast<float>(rgb.x()));
            }
          }
          nodes[static_cast<size_t>(j) * nx + i] = value;
        }
      }
    });
  }
  const float scale = static_cast<float>(env.panorama_scale);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    std::vector<Eigen::Vector3f> line(nx);
    const float inv_step = 1.0f / step;
    for (int y = rows.start; y < rows.end; ++y) {
      cv::Vec3f* out = image->ptr<cv::Vec3f>(y);
      int xa, xb;
      fe.CircleSpan(y, w, &xa, &xb);
      if (black || xa > xb) {
        std::fill(out, out + w, cv::Vec3f(0, 0, 0));
        continue;
      }
      std::fill(out, out + xa, cv::Vec3f(0, 0, 0));
      std::fill(out + xb + 1, out + w, cv::Vec3f(0, 0, 0));
      const int j = std::min(y / step, ny - 2);
      const float fy = static_cast<float>(y - j * step) * inv_step;
      const int i0 = xa / step, i1 = std::min(xb / step + 1, nx - 1);
      for (int i = i0; i <= i1; ++i) {
        line[i] = nodes[static_cast<size_t>(j) * nx + i] * (1 - fy) + nodes[static_cast<size_t>(j + 1) * nx + i] * fy;
      }
      for (int i = i0; i < i1; ++i) {
        const int xs = std::max(xa, i * step), xe = std::min(xb, (i + 1) * step - 1);
        const Eigen::Vector3f a = line[i], d = (line[i + 1] - line[i]) * inv_step;
        for (int x = xs; x <= xe; ++x) {
          const Eigen::Vector3f v = a + d * static_cast<float>(x - i * step);
          if (pano) {
            out[x] = scale * SamplePanorama(*env.panorama, v.cast<double>());  // atan2 needs no normalising
          } else {
            out[x] = cv::Vec3f(v.x(), v.y(), v.z());
          }
        }
      }
    }
  });
}

// One lamp's footprint: per-pixel coverage over its bounding box.
struct Footprint {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  std::vector<float> coverage;  // (x1 − x0 + 1) × (y1 − y0 + 1), row-major
  int Width() const { return x1 - x0 + 1; }
};

bool ComputeFootprint(const Fisheye& fe, const Eigen::Vector3d& c_cam, double radius, int n, Footprint* fp) {
  const double dist = c_cam.norm();
  if (!(dist > radius) || !(radius > 0)) return false;
  const Eigen::Vector3d axis = c_cam / dist;
  const double alpha = std::asin(radius / dist);
  const double theta_axis = std::atan2(std::hypot(axis.x(), axis.y()), axis.z());
  if (theta_axis - alpha >= fe.theta_model) return false;
  // Bounding box: a polar grid of directions over the slightly widened cone.
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  const double a_max = std::min(kPi, 1.02 * alpha + 1e-5);
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  int failed = 0;
  for (int ring = 0; ring <= kConeRings; ++ring) {
    const double a = a_max * ring / kConeRings;
    for (int k = 0; k < (ring == 0 ? 1 : kConeAzimuths); ++k) {
      const double phi = 2 * kPi * k / kConeAzimuths;
      const Eigen::Vector3d d = std::cos(a) * axis + std::sin(a) * (std::cos(phi) * e1 + std::sin(phi) * e2);
      const auto uv = Project(*fe.camera, d);
      if (!uv) {
        ++failed;
        continue;
      }
      u0 = std::min(u0, uv->x()), u1 = std::max(u1, uv->x());
      v0 = std::min(v0, uv->y()), v1 = std::max(v1, uv->y());
    }
  }
  if (!(u1 >= u0)) return false;
  // Where part of the cone leaves the model's domain, the grid's spacing bounds what it may have missed.
  const double margin = kBoxMarginPx + (failed > 0 ? 2.0 * std::max(fe.p[0], fe.p[1]) * a_max / kConeRings * 3.0 : 0.0);
  fp->x0 = static_cast<int>(std::floor(u0 - margin));
  fp->y0 = static_cast<int>(std::floor(v0 - margin));
  fp->x1 = static_cast<int>(std::ceil(u1 + margin));
  fp->y1 = static_cast<int>(std::ceil(v1 + margin));
  const int bw = fp->Width(), bh = fp->y1 - fp->y0 + 1;
  // Corner bearings (exact), then per-pixel coverage.
  std::vector<Eigen::Vector3d> corners(static_cast<size_t>(bw + 1) * (bh + 1));
  cv::parallel_for_(cv::Range(0, bh + 1), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      for (int i = 0; i <= bw; ++i) fe.Bearing(fp->x0 + i - 0.5, fp->y0 + j - 0.5, &corners[static_cast<size_t>(j) * (bw + 1) + i]);
    }
  });
  fp->coverage.assign(static_cast<size_t>(bw) * bh, 0.0f);
  const double cos_alpha = std::cos(alpha);
  cv::parallel_for_(cv::Range(0, bh), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      for (int i = 0; i < bw; ++i) {
        const Eigen::Vector3d* c[4] = {&corners[static_cast<size_t>(j) * (bw + 1) + i],
                                       &corners[static_cast<size_t>(j) * (bw + 1) + i + 1],
                                       &corners[static_cast<size_t>(j + 1) * (bw + 1) + i],
                                       &corners[static_cast<size_t>(j + 1) * (bw + 1) + i + 1]};
        const bool valid = c[0]->allFinite() && c[1]->allFinite() && c[2]->allFinite() && c[3]->allFinite();
        float cov = -1;  // unknown: supersample
        if (valid) {
          const Eigen::Vector3d centre = (*c[0] + *c[1] + *c[2] + *c[3]).normalized();
          double rho = 0;
          for (const Eigen::Vector3d* q : c) rho = std::max(rho, Angle(centre, *q));
          const double grow = kFootprintGrowth * rho + 1e-15;
          if (Angle(centre, axis) > alpha + rho + grow) {
            cov = 0;
          } else {
            const double cos_in = std::cos(std::max(0.0, alpha - grow));
            bool all_in = true;
            for (const Eigen::Vector3d* q : c) all_in = all_in && q->dot(axis) >= cos_in;
            if (all_in) cov = 1;
          }
        }
        if (cov < 0) {
          int hits = 0;
          const double u = fp->x0 + i - 0.5, v = fp->y0 + j - 0.5;
          for (int sy = 0; sy < n; ++sy) {
            for (int sx = 0; sx < n; ++sx) {
              Eigen::Vector3d b;
              if (fe.Bearing(u + (sx + 0.5) / n, v + (sy + 0.5) / n, &b) && b.dot(axis) >= cos_alpha) ++hits;
            }
          }
          cov = static_cast<float>(hits) / static_cast<float>(n * n);
        }
        fp->coverage[static_cast<size_t>(j) * bw + i] = cov;
      }
    }
  });
  return true;
}

}  // namespace

double LampBlobBrightness(double k1, double k2, double phi_rad, double theta_rad, double distance_m, double alpha) {
  const double intensity = std::max(0.0, k1 * phi_rad * phi_rad + k2);
  return intensity * (alpha * theta_rad * theta_rad + 1.0) / (distance_m * distance_m);
}

double LampBlobBrightness(const SpotLampModel& lamp, const Rigid3d& T_world_cam, double alpha) {
  const Eigen::Vector3d P = T_world_cam.translation;
  const Eigen::Vector3d to_probe = P - lamp.position_world;
  const double phi = Angle(lamp.direction_world, to_probe);
  const Eigen::Vector3d z_cam = T_world_cam.rotation * Eigen::Vector3d::UnitZ();
  const double theta = Angle(z_cam, -to_probe);
  return LampBlobBrightness(lamp.k1, lamp.k2, phi, theta, to_probe.norm(), alpha);
}

Eigen::Vector2d PanoramaPixelOfDirection(const Eigen::Vector3d& d, int width, int height) {
  const double a = std::atan2(d.y(), d.x());
  const double e = std::atan2(d.z(), std::sqrt(d.x() * d.x() + d.y() * d.y()));
  return Eigen::Vector2d((kPi - a) * width / (2 * kPi) - 0.5, (kPi / 2 - e) * height / kPi - 0.5);
}

Eigen::Vector3d DirectionOfPanoramaPixel(double column, double row, int width, int height) {
  const double a = kPi - (column + 0.5) * 2 * kPi / width;
  const double e = kPi / 2 - (row + 0.5) * kPi / height;
  return Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
}

cv::Mat RenderProbeHdr(const CameraIntrinsics& fisheye, const Rigid3d& T_world_cam, const std::vector<LampEmitter>& lamps,
                       const ProbeEnvironment& environment, const SensorNoise& noise, uint64_t seed,
                       const ProbeRenderOptions& options, std::vector<ProbeLampStats>* stats) {
  cv::Mat image;
  RenderProbeHdr(fisheye, T_world_cam, lamps, environment, noise, seed, options, stats, &image);
  return image;
}

void RenderProbeHdr(const CameraIntrinsics& fisheye, const Rigid3d& T_world_cam, const std::vector<LampEmitter>& lamps,
                    const ProbeEnvironment& environment, const SensorNoise& noise, uint64_t seed,
                    const ProbeRenderOptions& options, std::vector<ProbeLampStats>* stats, cv::Mat* image_out) {
  std::string why;
  if (!std::holds_alternative<KannalaBrandt>(fisheye.model)) {
    throw std::invalid_argument("RenderProbeHdr: the probe camera must be kannala_brandt, got " +
                                std::string(CameraModelName(fisheye.model)));
  }
  if (!ValidateIntrinsics(fisheye, &why)) throw std::invalid_argument("RenderProbeHdr: " + why);
  if (options.supersampling < 1 || options.environment_step_px < 1) {
    throw std::invalid_argument("RenderProbeHdr: supersampling and environment_step_px must be >= 1");
  }
  if (environment.panorama != nullptr && (environment.panorama->type() != CV_32FC3 || environment.panorama->empty())) {
    throw std::invalid_argument("RenderProbeHdr: the panorama must be a non-empty CV_32FC3 image");
  }
  Fisheye fe;
  fe.camera = &fisheye;
  fe.p = fisheye.params.data();
  fe.inverse = KannalaBrandtInverse(fe.p);
  fe.theta_model = fe.inverse.theta_max();
  const double theta_field = options.max_field_angle_rad > 0 ? std::min(options.max_field_angle_rad, fe.theta_model) : fe.theta_model;
  fe.thetad_field = KannalaBrandt::ThetaD(fe.p, theta_field);

  const int w = fisheye.width, h = fisheye.height;
  image_out->create(h, w, CV_32FC3);
  cv::Mat& image = *image_out;
  const Eigen::Matrix3d R_world_cam = T_world_cam.rotation.toRotationMatrix();
  RenderEnvironment(fe, R_world_cam, environment, options.environment_step_px, &image);

  // Footprints first (the environment behind every lamp is read before any lamp is drawn).
  const Rigid3d T_cam_world = T_world_cam.Inverse();
  std::vector<Footprint> footprints(lamps.size());
  std::vector<bool> drawn(lamps.size(), false);
  std::vector<cv::Mat> env_behind(lamps.size());
  if (stats != nullptr) stats->assign(lamps.size(), ProbeLampStats{});
  for (size_t l = 0; l < lamps.size(); ++l) {
    drawn[l] = ComputeFootprint(fe, T_cam_world * lamps[l].center_world, lamps[l].radius_m, options.supersampling, &footprints[l]);
    if (!drawn[l]) continue;
    const Footprint& fp = footprints[l];
    const cv::Rect roi = cv::Rect(fp.x0, fp.y0, fp.Width(), fp.y1 - fp.y0 + 1) & cv::Rect(0, 0, w, h);
    if (!roi.empty()) env_behind[l] = image(roi).clone();
  }
  for (size_t l = 0; l < lamps.size(); ++l) {
    if (!drawn[l]) continue;
    const Footprint& fp = footprints[l];
    const int bw = fp.Width(), bh = fp.y1 - fp.y0 + 1;
    double sum = 0, visible = 0, sx = 0, sy = 0;
    for (int j = 0; j < bh; ++j) {
      for (int i = 0; i < bw; ++i) {
        const double c = fp.coverage[static_cast<size_t>(j) * bw + i];
        if (c == 0) continue;
        const int x = fp.x0 + i, y = fp.y0 + j;
        sum += c;
        sx += c * x;
        sy += c * y;
        if (x >= 0 && x < w && y >= 0 && y < h && fe.InCircle(x, y)) visible += c;
      }
    }
    Footprint single;  // a lamp smaller than one sample: all of it into the pixel of its centre
    const Footprint* use = &fp;
    if (sum == 0) {
      const auto uv = Project(fisheye, T_cam_world * lamps[l].center_world);
      if (!uv) continue;
      single.x0 = single.x1 = static_cast<int>(std::floor(uv->x() + 0.5));
      single.y0 = single.y1 = static_cast<int>(std::floor(uv->y() + 0.5));
      single.coverage = {1.0f};
      sum = 1, sx = single.x0, sy = single.y0;
      const bool inside = single.x0 >= 0 && single.x0 < w && single.y0 >= 0 && single.y0 < h;
      visible = inside && fe.InCircle(single.x0, single.y0) ? 1 : 0;
      use = &single;
    }
    const double k = lamps[l].brightness / sum;
    if (stats != nullptr) {
      ProbeLampStats& s = (*stats)[l];
      s.in_view = visible > 0;
      s.coverage_px = sum;
      s.pixel_radiance = k;
      s.visible_fraction = visible / sum;
      s.centroid_px = Eigen::Vector2d(sx / sum, sy / sum);
      s.x0 = fp.x0, s.y0 = fp.y0, s.x1 = fp.x1, s.y1 = fp.y1;
    }
    const Eigen::Vector3d& wgt = lamps[l].rgb_weight;
    const cv::Vec3d lamp_bgr(k * wgt.z(), k * wgt.y(), k * wgt.x());
    const int uw = use->Width();
    for (int y = std::max(0, use->y0); y <= std::min(h - 1, use->y1); ++y) {
      cv::Vec3f* row = image.ptr<cv::Vec3f>(y);
      for (int x = std::max(0, use->x0); x <= std::min(w - 1, use->x1); ++x) {
        const double c = use->coverage[static_cast<size_t>(y - use->y0) * uw + (x - use->x0)];
        if (c == 0 || !fe.InCircle(x, y)) continue;
        cv::Vec3f env(0, 0, 0);
        if (use == &fp && !env_behind[l].empty()) {
          env = env_behind[l].at<cv::Vec3f>(y - std::max(0, fp.y0), x - std::max(0, fp.x0));
        }
        for (int ch = 0; ch < 3; ++ch) row[x][ch] = static_cast<float>(row[x][ch] + c * (lamp_bgr[ch] - env[ch]));
      }
    }
  }

  if (!noise.IsZero()) {
    cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        Rng rng = Rng::ForStream(seed, static_cast<uint64_t>(y));
        float* row = image.ptr<float>(y);
        const bool constant = noise.shot_gain == 0.0;
        int xa, xb;
        fe.CircleSpan(y, w, &xa, &xb);
        for (int x = xa; x <= xb; ++x) {
          for (int ch = 0; ch < 3; ++ch) {
            float& v = row[3 * x + ch];
            const double sigma = constant ? noise.read_sigma : noise.Sigma(v);
            v = static_cast<float>(v + sigma * rng.Normal());
          }
        }
      }
    });
  }
}

cv::Mat RenderProbeFromPanorama(const CameraIntrinsics& fisheye, const Rigid3d& T_world_cam, const cv::Mat& equirect,
                                double scale, const SensorNoise& noise, uint64_t seed, const ProbeRenderOptions& options) {
  ProbeEnvironment env;
  env.panorama = &equirect;
  env.panorama_scale = scale;
  return RenderProbeHdr(fisheye, T_world_cam, {}, env, noise, seed, options);
}

}  // namespace lightcap::sim
