// probes/captures.yaml (lightcap.captures/1) and blobs.yaml (lightcap.blobs/1): docs/formats.md "Session folder"
// and "Probe blobs".
//
// The simulator writes probes/blobs.yaml at features level; the host's blob detector writes the same format to
// out/blobs.yaml. Readers are strict (unknown keys, wrong types, index order) and throw InputError
// "file:line: field: problem"; writers replace the file atomically.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lightcap::session {

inline constexpr std::string_view kCapturesFormat = "lightcap.captures/1";
inline constexpr std::string_view kBlobsFormat = "lightcap.blobs/1";

// One LDR exposure of a probe: file relative to the session folder, exposure time in seconds (> 0).
struct ProbeBracket {
  std::string file;
  double exposure_time_s = 0.0;
};

// One probe capture.
struct ProbeCapture {
  int probe_index = 0;               // equal to its position in ProbeCaptures::captures
  int64_t capture_timestamp_ns = 0;  // host clock at the shutter
  std::string hdr_file;              // linear HDR image relative to the session folder; empty = none
  std::vector<ProbeBracket> brackets;
};

struct ProbeCaptures {
  std::string camera_id;  // the probe camera in studio.yaml
  std::vector<ProbeCapture> captures;
};

std::string ProbeCapturesToYaml(const ProbeCaptures& captures);
ProbeCaptures ParseProbeCaptures(const std::string& yaml_text, const std::string& file_name_for_errors);
ProbeCaptures ReadProbeCaptures(const std::filesystem::path& path);
void WriteProbeCaptures(const ProbeCaptures& captures, const std::filesystem::path& path);

// One light blob in a probe image (DESIGN §2.3–2.5).
struct ProbeBlob {
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  // OpenCV pixel convention, full-resolution image
  double brightness_sum = 0.0;                            // B: sum of linear HDR pixel values over the blob, ≥ 0
  double area_px = 0.0;                                   // > 0, pixels²
  bool saturated = false;  // clipped even in the shortest exposure: brightness_sum is a lower bound
};

struct ProbeBlobList {
  int probe_index = 0;           // as in captures.yaml
  std::vector<ProbeBlob> blobs;  // raster order of the centroids (y, then x)
};

struct ProbeBlobs {
  std::string camera_id;
  std::vector<ProbeBlobList> probes;  // in probe_index order
};

std::string ProbeBlobsToYaml(const ProbeBlobs& blobs);
ProbeBlobs ParseProbeBlobs(const std::string& yaml_text, const std::string& file_name_for_errors);
ProbeBlobs ReadProbeBlobs(const std::filesystem::path& path);
void WriteProbeBlobs(const ProbeBlobs& blobs, const std::filesystem::path& path);

// Sorts blobs into the file's raster order: by centroid y, then x.
void SortBlobsRaster(std::vector<ProbeBlob>* blobs);

}  // namespace lightcap::session
