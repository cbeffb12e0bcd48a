// USD (.usda text) export: SphereLight + ShapingAPI per light, Camera prims (docs/exports.md "USD").
#pragma once

#include <filesystem>
#include <string>

#include "host/export/export_scene.h"

namespace lightcap::exporter {

// Radius of the exported SphereLights (metres): the intensity convention is I = L·π·r² (docs/exports.md).
inline constexpr double kUsdLightRadiusM = 0.05;

// The .usda text. `ies_folder` is the IES files' folder relative to the .usda ("ies"): each light's `ies`
// variant references <ies_folder>/<id>.ies.
std::string UsdaText(const ExportScene& scene, const std::string& ies_folder);

void WriteUsda(const ExportScene& scene, const std::string& ies_folder, const std::filesystem::path& path);

}  // namespace lightcap::exporter
