// handeye/pattern_points.yaml (format lightcap.handeye_points/1, docs/registration.md "Hand-eye session data"):
// the probe camera's view of the standing pattern at every hand-eye station, simulated features level.
//
// The station list itself is handeye/captures.yaml, the format of probes/captures.yaml (probe_files.h). The
// reader is strict (unknown keys, wrong types, index order, point ids outside the pattern or repeated, a points /
// point_ids length mismatch) and throws InputError "file:line: field: problem"; the writer replaces the file
// atomically and writes doubles with 17 significant digits (they read back bit-identical).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lightcap::session {

inline constexpr std::string_view kHandEyePointsFormat = "lightcap.handeye_points/1";

// The pattern points the probe camera detected at one station.
struct HandEyeCapturePoints {
  int index = 0;                        // station index, as in handeye/captures.yaml
  std::vector<Eigen::Vector2d> points;  // pixels (OpenCV convention), one per entry of point_ids
  std::vector<int> point_ids;           // object point of each entry (pattern row-major order, 0-based)
  double sigma_px = 0.0;                // σ of each coordinate, ≥ 0 (0: noise-free simulation)
};

struct HandEyePoints {
  std::string camera_id;                       // the probe camera in studio.yaml
  std::vector<HandEyeCapturePoints> captures;  // in index order; a station without points is left out
};

std::string HandEyePointsToYaml(const HandEyePoints& points);
// num_pattern_points: rows × cols of the studio's pattern (point ids must be below it); 0 = not checked.
HandEyePoints ParseHandEyePoints(const std::string& yaml_text, const std::string& file_name_for_errors,
                                 int num_pattern_points = 0);
HandEyePoints ReadHandEyePoints(const std::filesystem::path& path, int num_pattern_points = 0);
void WriteHandEyePoints(const HandEyePoints& points, const std::filesystem::path& path);

}  // namespace lightcap::session
