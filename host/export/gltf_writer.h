// glTF 2.0 export with KHR_lights_punctual spot lights and the cameras (docs/exports.md "glTF").
#pragma once

#include <filesystem>
#include <string>

#include "host/export/export_scene.h"

namespace lightcap::exporter {

// The .gltf JSON text (tinygltf's serializer; no buffers, no images).
std::string GltfText(const ExportScene& scene);

// Writes GltfText atomically to `path`.
void WriteGltf(const ExportScene& scene, const std::filesystem::path& path);

}  // namespace lightcap::exporter
