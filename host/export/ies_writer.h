// IES LM-63-2002 photometric files of the exported lights (docs/exports.md "IES").
#pragma once

#include <filesystem>
#include <string>

#include "host/export/export_scene.h"

namespace lightcap::exporter {

// The file's text: Type C, one horizontal angle (rotationally symmetric), I(φ) at φ = 0, 1, …, 180° and at the
// cut-off φ0 (0 there: the table then holds the curve's kink exactly).
std::string IesText(const ExportLight& light, const std::string& session_name, bool photometric);

// Writes `dir`/<id>.ies for every light (atomically); returns the paths written.
std::vector<std::filesystem::path> WriteIesFiles(const ExportScene& scene, const std::filesystem::path& dir);

}  // namespace lightcap::exporter
