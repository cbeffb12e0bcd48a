// The calibration report: residual plots per camera, the reprojection-error histogram (PNG, OpenCV drawing), and a
// summary in YAML (per-camera and per-view RMS, σs, rejected points, notes) — docs/calibration.md "Report".
//
//   WriteCalibrationOutputs(data, result, session_paths.OutDir());
//   // out/calibration.yaml, out/calibration_summary.yaml, out/calibration_report/*.png
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "host/calib/calibrator.h"

namespace lightcap::calib {

// Files written by WriteCalibrationReport / WriteCalibrationOutputs, relative to the output folder.
inline constexpr const char* kCalibrationFile = "calibration.yaml";
inline constexpr const char* kCalibrationSummaryFile = "calibration_summary.yaml";
inline constexpr const char* kCalibrationReportDir = "calibration_report";

// PNGs in `dir` (created): residuals_<camera id>.png — the 2-D reprojection errors of the camera's points at the
// final estimate (inliers grey-blue, rejected red), with circles at 1, 3 and 5 × the camera's RMS, axes in pixels;
// error_histogram.png — the distribution of |e| (pixels) over all cameras' inliers, one colour per camera, with the
// overall RMS marked. Returns the file names written. InputError when a file cannot be written.
std::vector<std::string> WriteCalibrationReport(const CalibrationData& data, const CalibrationResult& result,
                                                const std::filesystem::path& dir);

// The summary as YAML text (format lightcap.calibration_summary/1): solver outcome, costs, χ² check, per camera
// (model, parameters and σs, RMS, points, rejected, initialisation), per view (RMS, points, cameras), rejected
// points (camera, view, point, error) and notes.
std::string CalibrationSummaryYaml(const CalibrationData& data, const CalibrationResult& result);

// Writes <dir>/calibration.yaml (common/io/calibration_file.h), <dir>/calibration_summary.yaml and the report
// folder. Returns the paths written, relative to `dir`. InputError naming the file on failure (a camera model the
// calibration file cannot hold included: see ToMultiCameraCalibration).
std::vector<std::string> WriteCalibrationOutputs(const CalibrationData& data, const CalibrationResult& result,
                                                 const std::filesystem::path& dir);

}  // namespace lightcap::calib
