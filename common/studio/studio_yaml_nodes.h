// Node-level readers of studio.yaml's parts, for files that embed them (session truth, scenarios).
//
// Each takes a YamlNode (common/io/yaml_reader.h, which exposes yaml-cpp: include from .cc files only) and throws
// its one-line InputError "file:line: field.path: problem". They check the syntax and ranges of the part itself;
// the rules that span a whole studio are FindStudioProblem()'s (common/studio/studio.h).
#pragma once

#include "common/io/yaml_reader.h"
#include "common/studio/studio.h"

namespace lightcap {

// A pose {rotation_wxyz, translation_m} or {matrix} (docs/formats.md "Pose"): quaternion norm within 1e-3 of 1,
// normalised (one already unit to rounding, as lightcap writes them, is kept bit for bit, so files round-trip
// exactly); a row-major 4x4 matrix orthonormal within 1e-6, projected onto the nearest rotation.
Rigid3d ParsePoseNode(const YamlNode& node);

// {model, image_width, image_height, params}: a known model and, when params is present (required when
// `params_required`), exactly CameraModelNumParams(model) numbers. Values are not validated here.
CameraIntrinsics ParseIntrinsicsNode(const YamlNode& node, bool params_required);

// {kind, rows, cols, spacing_m, circle_diameter_m} (circle_diameter_m for asymmetric_circles only).
CalibrationPattern ParsePatternNode(const YamlNode& node);

}  // namespace lightcap
