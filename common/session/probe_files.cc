// Reading and writing probes/captures.yaml and blobs.yaml.
#include "common/session/probe_files.h"

#include <algorithm>

#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/session/yaml_fields.h"

namespace lightcap::session {
namespace {

void CheckIndex(const YamlNode& node, int expected) {
  const int index = node.AsInt();
  if (index != expected) {
    node.Fail("expected probe index " + std::to_string(expected) + " (entries in index order from 0), got " +
              std::to_string(index));
  }
}

}  // namespace

std::string ProbeCapturesToYaml(const ProbeCaptures& captures) {
  std::string out = "# lightcap probe captures; format: docs/formats.md, \"Session folder\".\n";
  out += "format: " + std::string(kCapturesFormat) + "\n";
  out += "camera_id: " + YamlQuoted(captures.camera_id) + "\n";
  out += captures.captures.empty() ? "captures: []\n" : "captures:\n";
  for (const ProbeCapture& c : captures.captures) {
    out += "  - probe_index: " + std::to_string(c.probe_index) + "\n";
    out += "    capture_timestamp_ns: " + std::to_string(c.capture_timestamp_ns) + "\n";
    if (!c.hdr_file.empty()) out += "    hdr_file: " + YamlQuoted(c.hdr_file) + "\n";
    if (!c.brackets.empty()) {
      out += "    brackets:\n";
      for (const ProbeBracket& b : c.brackets) {
        out += "      - {file: " + YamlQuoted(b.file) + ", exposure_time_s: " + YamlNumber(b.exposure_time_s) + "}\n";
      }
    }
  }
  return out;
}

ProbeCaptures ParseProbeCaptures(const std::string& yaml_text, const std::string& file_name_for_errors) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name_for_errors);
  const YamlNode root = doc.Root();
  CheckFormat(root, kCapturesFormat);
  root.CheckKeys({"format", "camera_id", "captures"});
  ProbeCaptures out;
  out.camera_id = root.Required("camera_id").AsNonEmptyString();
  const std::optional<YamlNode> list = root.Optional("captures");
  if (!list) return out;
  for (const YamlNode& node : list->Elements()) {
    node.CheckKeys({"probe_index", "capture_timestamp_ns", "hdr_file", "brackets"});
    ProbeCapture c;
    c.probe_index = static_cast<int>(out.captures.size());
    CheckIndex(node.Required("probe_index"), c.probe_index);
    c.capture_timestamp_ns = ReadInt64(node.Required("capture_timestamp_ns"));
    c.hdr_file = node.OptionalString("hdr_file", "");
    if (const std::optional<YamlNode> brackets = node.Optional("brackets")) {
      for (const YamlNode& b : brackets->Elements()) {
        b.CheckKeys({"file", "exposure_time_s"});
        c.brackets.push_back({b.Required("file").AsNonEmptyString(), b.Required("exposure_time_s").AsPositiveDouble()});
      }
    }
    out.captures.push_back(std::move(c));
  }
  return out;
}

ProbeCaptures ReadProbeCaptures(const std::filesystem::path& path) {
  return ParseProbeCaptures(ReadTextFile(path), path.string());
}

void WriteProbeCaptures(const ProbeCaptures& captures, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, ProbeCapturesToYaml(captures));
}

std::string ProbeBlobsToYaml(const ProbeBlobs& blobs) {
  std::string out = "# lightcap probe blobs; format: docs/formats.md, \"Probe blobs\".\n";
  out += "format: " + std::string(kBlobsFormat) + "\n";
  out += "camera_id: " + YamlQuoted(blobs.camera_id) + "\n";
  out += blobs.probes.empty() ? "probes: []\n" : "probes:\n";
  for (const ProbeBlobList& p : blobs.probes) {
    out += "  - probe_index: " + std::to_string(p.probe_index) + "\n";
    out += p.blobs.empty() ? "    blobs: []\n" : "    blobs:\n";
    for (const ProbeBlob& b : p.blobs) {
      out += "      - {x: " + YamlNumber(b.centroid_px.x()) + ", y: " + YamlNumber(b.centroid_px.y()) +
             ", brightness_sum: " + YamlNumber(b.brightness_sum) + ", area_px: " + YamlNumber(b.area_px) +
             ", saturated: " + (b.saturated ? "true" : "false") + "}\n";
    }
  }
  return out;
}

ProbeBlobs ParseProbeBlobs(const std::string& yaml_text, const std::string& file_name_for_errors) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name_for_errors);
  const YamlNode root = doc.Root();
  CheckFormat(root, kBlobsFormat);
  root.CheckKeys({"format", "camera_id", "probes"});
  ProbeBlobs out;
  out.camera_id = root.Required("camera_id").AsNonEmptyString();
  const std::optional<YamlNode> list = root.Optional("probes");
  if (!list) return out;
  for (const YamlNode& node : list->Elements()) {
    node.CheckKeys({"probe_index", "blobs"});
    ProbeBlobList p;
    p.probe_index = static_cast<int>(out.probes.size());
    CheckIndex(node.Required("probe_index"), p.probe_index);
    if (const std::optional<YamlNode> blobs = node.Optional("blobs")) {
      for (const YamlNode& b : blobs->Elements()) {
        b.CheckKeys({"x", "y", "brightness_sum", "area_px", "saturated"});
        ProbeBlob blob;
        blob.centroid_px = Eigen::Vector2d(b.Required("x").AsDouble(), b.Required("y").AsDouble());
        blob.brightness_sum = b.Required("brightness_sum").AsDoubleInRange(0.0, 1e300);
        blob.area_px = b.Required("area_px").AsPositiveDouble();
        blob.saturated = b.Required("saturated").AsBool();
        p.blobs.push_back(blob);
      }
    }
    out.probes.push_back(std::move(p));
  }
  return out;
}

ProbeBlobs ReadProbeBlobs(const std::filesystem::path& path) {
  return ParseProbeBlobs(ReadTextFile(path), path.string());
}

void WriteProbeBlobs(const ProbeBlobs& blobs, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, ProbeBlobsToYaml(blobs));
}

void SortBlobsRaster(std::vector<ProbeBlob>* blobs) {
  std::stable_sort(blobs->begin(), blobs->end(), [](const ProbeBlob& a, const ProbeBlob& b) {
    return a.centroid_px.y() != b.centroid_px.y() ? a.centroid_px.y() < b.centroid_px.y()
                                                  : a.centroid_px.x() < b.centroid_px.x();
  });
}

}  // namespace lightcap::session
