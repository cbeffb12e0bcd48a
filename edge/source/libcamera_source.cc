// libcamera camera discovery (the capture source proper builds on this file).
#include "edge/source/libcamera_source.h"

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/property_ids.h>

#include <memory>

namespace lightcap::edge {

LibcameraProbe ProbeLibcamera() {
  LibcameraProbe probe;
  probe.libcamera_version = libcamera::CameraManager::version();
  auto manager = std::make_unique<libcamera::CameraManager>();
  const int ret = manager->start();
  if (ret < 0) {
    probe.start_error = ret;
    return probe;
  }
  probe.manager_started = true;
  for (const std::shared_ptr<libcamera::Camera>& camera : manager->cameras()) {
    LibcameraCameraInfo info;
    info.id = camera->id();
    if (auto model = camera->properties().get(libcamera::properties::Model)) info.model = *model;
    probe.cameras.push_back(std::move(info));
  }
  manager->stop();
  return probe;
}

std::string DescribeLibcameraProbe(const LibcameraProbe& probe) {
  std::string text = "libcamera " + probe.libcamera_version + ": ";
  if (!probe.manager_started) {
    return text + "camera manager failed to start (error " + std::to_string(probe.start_error) + ")";
  }
  text += std::to_string(probe.cameras.size()) + (probe.cameras.size() == 1 ? " camera" : " cameras");
  if (probe.cameras.empty()) return text + " (no camera connected, or the unit lacks access to /dev/media*)";
  for (const LibcameraCameraInfo& c : probe.cameras) {
    text += "; " + c.id + (c.model.empty() ? "" : " (" + c.model + ")");
  }
  return text;
}

}  // namespace lightcap::edge
