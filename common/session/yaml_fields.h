// YAML field readers and text writers shared by the session files and the scenario file (include from .cc only).
//
// Readers take a YamlNode (common/io/yaml_reader.h, which exposes yaml-cpp: link yaml-cpp where this is used)
// and throw its one-line InputError "file:line: field.path: problem". Writers produce block YAML text by hand
// so that the output is byte-stable: doubles with 17 significant digits (they read back bit-identical).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/io/yaml_reader.h"
#include "common/studio/studio.h"

namespace lightcap::session {

// --- reading ---

// An integer that fits int64 / uint64 (written without fraction or exponent): timestamps in ns, seeds.
int64_t ReadInt64(const YamlNode& node);
uint64_t ReadUint64(const YamlNode& node);
// Exactly 2 / 3 finite numbers.
Eigen::Vector2d ReadVector2(const YamlNode& node);
Eigen::Vector3d ReadVector3(const YamlNode& node);
// Poses are read with studio.yaml's ParsePoseNode (common/studio/studio_yaml_nodes.h).
// studio.yaml's intrinsics (ParseIntrinsicsNode), image sizes in [1, 100000], params (required when
// `params_required`) checked with ValidateIntrinsics when present.
CameraIntrinsics ReadIntrinsics(const YamlNode& node, bool params_required);
// studio.yaml's `pattern` map (ParsePatternNode), with FindStudioProblem's rules.
CalibrationPattern ReadPattern(const YamlNode& node);
// A sequence of strings (each not empty).
std::vector<std::string> ReadStrings(const YamlNode& node);
// Checks the `format` field of `root` against `expected` ("lightcap.truth/1"): a wrong value names both.
void CheckFormat(const YamlNode& root, std::string_view expected);

// --- writing ---

// "%.17g" (a '.0' is inserted before an exponent that has no '.', so YAML 1.1 readers see a float).
std::string YamlNumber(double value);
// A double-quoted YAML string with \" \\ and control characters escaped.
std::string YamlQuoted(std::string_view text);
// "[a, b, c]" of YamlNumber.
std::string YamlNumbers(const std::vector<double>& values);
std::string YamlVector(const Eigen::Vector3d& v);
// "[a, b]" of plain identifiers (ids are restricted to letters, digits, '_', '-', '.').
std::string YamlIdList(const std::vector<std::string>& ids);
// "{rotation_wxyz: [w, x, y, z], translation_m: [x, y, z]}" with w ≥ 0.
std::string YamlPose(const Rigid3d& pose);
// "{model: m, image_width: w, image_height: h, params: [...]}" (params left out when empty).
std::string YamlIntrinsics(const CameraIntrinsics& intrinsics);
// "{kind: k, rows: r, cols: c, spacing_m: s[, circle_diameter_m: d]}".
std::string YamlPattern(const CalibrationPattern& pattern);

}  // namespace lightcap::session
