// lights_export.json: the exported lights with their cone fits, for scripts (docs/exports.md).
#pragma once

#include <filesystem>
#include <string>

#include "host/export/export_scene.h"

namespace lightcap::exporter {

inline constexpr const char* kExportJsonFormat = "lightcap.lights_export/1";

std::string ExportJsonText(const ExportScene& scene);
void WriteExportJson(const ExportScene& scene, const std::filesystem::path& path);

}  // namespace lightcap::exporter
