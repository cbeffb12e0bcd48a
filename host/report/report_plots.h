// The plots of lightcap report (docs/report.md "What the page holds"), drawn with OpenCV: the studio plan in a top
// and a side view, a light's fall-off over its measurements, and colour maps of the floor with a colour bar.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "host/report/floor_illuminance.h"
#include "host/report/report_inputs.h"

namespace lightcap::report {

// What the plan views draw (world frame, metres).
struct PlanLight {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();  // unit
  double cutoff_rad = 0.0;                                // φ0
  double beam_angle_rad = 0.0;                            // full angle at 50 % of the peak
  std::optional<Eigen::Matrix3d> covariance_m2;           // of the position
};

struct PlanScene {
  std::vector<PlanLight> lights;
  std::vector<Eigen::Vector3d> probes;
  std::vector<ReportCamera> cameras;
};

// The drawable lights, probes and cameras of the inputs.
PlanScene MakePlanScene(const ReportInputs& in);

enum class PlanView {
  kTop,   // looking down: x right, y up
  kSide,  // looking along +y (from the front): x right, z up
};

// Plan length of the drawn cones (slant length of their generators) and frusta depth, metres.
inline constexpr double kConeLengthM = 1.5;
inline constexpr double kFrustumDepthM = 0.4;

// A view of the scene, `width` pixels wide: 0.5 m grid (1 m labelled), a 1 m scale bar, each light's cone to its
// cut-off φ0 (filled) and to half its beam angle (outline), its beam axis, its position's 1σ ellipse scaled by
// `sigma_scale`, the probes as dots, the cameras as frusta. *sigma_scale_out (if not null) receives the scale used:
// `sigma_scale` when > 0, else the 1-2-5 number that makes the largest semi-major axis at most ≈ 20 px.
cv::Mat DrawPlanView(const PlanScene& scene, PlanView view, double sigma_scale = 0.0, double* sigma_scale_out = nullptr,
                     int width = 900);

// A light's fall-off: its measurements (phi_deg, intensity/k2; saturated ones as red crosses) and the fitted
// curve (k1·φ² + k2)/k2 up to φ0, with the 50 % level and the beam half-angle marked.
cv::Mat DrawFalloffPlot(const ReportLight& light, int width = 640, int height = 360);

// A colour map of a floor map (CV_64F, FloorGrid layout), north (y) up, with axes in metres and a colour bar.
struct MapStyle {
  std::string title;
  std::string units;  // colour bar label, e.g. "lux"
  double vmin = 0.0, vmax = 1.0;
  bool diverging = false;         // blue (vmin) – white – red (vmax), else a sequential map (inferno)
  const cv::Mat* mask = nullptr;  // CV_8U: cells with 0 are drawn grey ("not compared")
  std::vector<std::pair<Eigen::Vector2d, std::string>> markers;  // light positions (x, y) and ids
};
cv::Mat DrawFloorMap(const cv::Mat& values, const FloorGrid& grid, const MapStyle& style, int map_width = 520);

// PNG bytes of an image (cv::imencode); std::runtime_error when OpenCV cannot encode it (a bug).
std::vector<unsigned char> EncodePng(const cv::Mat& image);

}  // namespace lightcap::report
