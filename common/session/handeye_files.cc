// Reading and writing handeye/pattern_points.yaml.
#include "common/session/handeye_files.h"

#include <set>

#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/session/yaml_fields.h"

namespace lightcap::session {

std::string HandEyePointsToYaml(const HandEyePoints& points) {
  std::string out = "# lightcap hand-eye pattern points; format: docs/registration.md, \"Hand-eye session data\".\n";
  out += "format: " + std::string(kHandEyePointsFormat) + "\n";
  out += "camera: " + points.camera_id + "\n";
  out += points.captures.empty() ? "captures: []\n" : "captures:\n";
  for (const HandEyeCapturePoints& c : points.captures) {
    out += "  - index: " + std::to_string(c.index) + "\n";
    out += "    points: [";
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      out += (i == 0 ? "[" : ", [") + YamlNumber(c.points[i].x()) + ", " + YamlNumber(c.points[i].y()) + "]";
    }
    out += "]\n    point_ids: [";
    for (std::size_t i = 0; i < c.point_ids.size(); ++i) out += (i == 0 ? "" : ", ") + std::to_string(c.point_ids[i]);
    out += "]\n    sigma_px: " + YamlNumber(c.sigma_px) + "\n";
  }
  return out;
}

HandEyePoints ParseHandEyePoints(const std::string& yaml_text, const std::string& file_name_for_errors,
                                 int num_pattern_points) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name_for_errors);
  const YamlNode root = doc.Root();
  CheckFormat(root, kHandEyePointsFormat);
  root.CheckKeys({"format", "camera", "captures"});
  HandEyePoints out;
  out.camera_id = root.Required("camera").AsNonEmptyString();
  const std::optional<YamlNode> list = root.Optional("captures");
  if (!list) return out;
  for (const YamlNode& node : list->Elements()) {
    node.CheckKeys({"index", "points", "point_ids", "sigma_px"});
    HandEyeCapturePoints c;
    const YamlNode index = node.Required("index");
    c.index = index.AsIntInRange(0, 1000000);
    if (!out.captures.empty() && c.index <= out.captures.back().index) {
      index.Fail("expected an index above " + std::to_string(out.captures.back().index) +
                 " (entries in increasing station order)");
    }
    for (const YamlNode& p : node.Required("points").Elements()) c.points.push_back(ReadVector2(p));
    const YamlNode ids = node.Required("point_ids");
    std::set<int> seen;
    for (const YamlNode& id : ids.Elements()) {
      const int v = id.AsIntInRange(0, num_pattern_points > 0 ? num_pattern_points - 1 : 1000000);
      if (!seen.insert(v).second) id.Fail("point id " + std::to_string(v) + " is repeated");
      c.point_ids.push_back(v);
    }
    if (c.point_ids.size() != c.points.size()) {
      ids.Fail("has " + std::to_string(c.point_ids.size()) + " entries for " + std::to_string(c.points.size()) +
               " points");
    }
    const YamlNode sigma = node.Required("sigma_px");
    c.sigma_px = sigma.AsDouble();
    if (!(c.sigma_px >= 0.0 && c.sigma_px < 1e6)) sigma.Fail("must be ≥ 0 px, got " + sigma.AsString());
    out.captures.push_back(std::move(c));
  }
  return out;
}

HandEyePoints ReadHandEyePoints(const std::filesystem::path& path, int num_pattern_points) {
  return ParseHandEyePoints(ReadTextFile(path), path.string(), num_pattern_points);
}

void WriteHandEyePoints(const HandEyePoints& points, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, HandEyePointsToYaml(points));
}

}  // namespace lightcap::session
