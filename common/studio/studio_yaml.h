// Reading and writing studio.yaml (format lightcap.studio/1, docs/formats.md "Studio description").
//
// Reading is strict: unknown keys, repeated keys, wrong types, unknown names and every rule of
// FindStudioProblem() stop with an InputError whose what() is one line, "file:line: field.path: problem":
//   studio.yaml:23: cameras[2].intrinsics.model: unknown camera model 'fishy' (allowed: pinhole_brown_conrady, ...)
// Angles in the file are degrees, lengths metres; the Studio holds radians and metres.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "common/studio/studio.h"

namespace lightcap {

// The value of the `format` key this build reads and writes.
inline constexpr std::string_view kStudioFormat = "lightcap.studio/1";

// Reads and checks a studio file. Throws InputError (file named as `path` was given) on any problem,
// including a missing or unreadable file (with the system's reason).
Studio LoadStudio(const std::filesystem::path& path);

// Parses and checks studio YAML text; `file_name_for_errors` is the file part of error messages.
Studio ParseStudio(const std::string& yaml_text, const std::string& file_name_for_errors);

// LoadStudio for code that must not throw (the edge): on failure returns false, leaves *studio unchanged and
// puts the one-line message into *why (when not null).
[[nodiscard]] bool TryLoadStudio(const std::filesystem::path& path, Studio* studio, std::string* why) noexcept;

// studio.yaml text for `studio`, `format` first, every number in the shortest form that reads back to the same
// double (angles: the shortest degrees that convert back to the same radians), poses as rotation_wxyz (w ≥ 0)
// + translation_m. Does not check the studio; ParseStudio(StudioToYaml(s)) == s for a valid s, except that a
// rotation read back from its quaternion may differ from the original matrix by a few 1e-16.
std::string StudioToYaml(const Studio& studio);

// Checks `studio` (InputError naming `path` and the field when FindStudioProblem finds a problem), then writes
// StudioToYaml to `path` through a temporary file in the same folder and a rename, so a reader never sees half a
// file. InputError with the system's reason when the file cannot be written.
void SaveStudio(const Studio& studio, const std::filesystem::path& path);

}  // namespace lightcap
