// The libcamera path of the edge: the cameras libcamera sees on this unit, and the capture source
// (MakeLibcameraSource in sources.h). All libcamera code lives in libcamera_source.cc so that it can be rebuilt
// against a target's own (newer) libcamera; this header names no libcamera type.
#pragma once

#include <string>
#include <vector>

namespace lightcap::edge {

struct LibcameraCameraInfo {
  std::string id;     // libcamera's camera id (stable across boots for a given port)
  std::string model;  // sensor model from the camera properties, "" when libcamera does not report it
};

struct LibcameraProbe {
  bool manager_started = false;  // false: CameraManager::start() failed (no media devices, permissions)
  int start_error = 0;           // negative errno from CameraManager::start() when it failed
  std::string libcamera_version;
  std::vector<LibcameraCameraInfo> cameras;
};

// Starts a libcamera CameraManager, lists its cameras and stops it. Never throws.
[[nodiscard]] LibcameraProbe ProbeLibcamera();

// One line describing the probe result, e.g. "libcamera v0.0.3: 0 cameras (no camera connected?)".
std::string DescribeLibcameraProbe(const LibcameraProbe& probe);

}  // namespace lightcap::edge
