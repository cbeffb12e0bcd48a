// Shared pieces of the host's reports: number formatting for YAML summaries, PNG output, and the 2-D residual
// scatter plot (OpenCV drawing) that the calibration and registration reports both draw.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace lightcap::report {

// Colours (BGR) of every report: text and frames, grid lines, inliers, rejected points.
cv::Scalar Ink();
cv::Scalar GridColour();
cv::Scalar InlierColour();
cv::Scalar RejectedColour();
// A distinct colour per series (camera), cycling after 8.
cv::Scalar SeriesColour(int index);

// "%.10g" — shortest readable number for YAML files; Fixed(v, d): "%.*f".
std::string Num(double v);
std::string Fixed(double v, int digits);
// A YAML double-quoted scalar; a flow sequence "[a, b, c]" of Num()s.
std::string YamlQuote(const std::string& s);
std::string YamlList(const std::vector<double>& v);
// A file-name-safe version of an id: anything but letters, digits, '_', '-', '.' becomes '_'.
std::string SafeFileName(const std::string& id);

// Creates `dir` (and parents); InputError naming it when that fails.
void CreateReportDir(const std::filesystem::path& dir);
// Writes a PNG; InputError naming the file when OpenCV cannot.
void WritePng(const cv::Mat& image, const std::filesystem::path& path);

// One 2-D residual (pixels, u right, v down) of a scatter plot.
struct ResidualPoint {
  Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();
  bool inlier = true;
};

// A size×size scatter of residuals around the origin (inliers blue, rejected red), circles at 1, 3, 5 × rms_px, the
// range chosen to hold 99 % of the points; `title` on top, `footer` at the bottom.
cv::Mat ResidualScatter(const std::vector<ResidualPoint>& points, double rms_px, const std::string& title,
                        const std::string& footer, int size = 640);

}  // namespace lightcap::report
