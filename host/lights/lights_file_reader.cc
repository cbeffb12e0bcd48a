// Reading out/lights.json back (compare, export, report): apart from the writer so that it builds without the
// fall-off fit's solver (lightcap::host_files, the fuzz targets).
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "host/lights/lights_file.h"

namespace lightcap::lights {
namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void Bad(const std::filesystem::path& path, const std::string& field, const std::string& problem) {
  throw InputError(InputLocation{path.string(), 0, field}, problem);
}

// Where the parser is: a stack of the open objects (their last key) and arrays (their element count).
class JsonPath {
 public:
  bool Event(nlohmann::json::parse_event_t event, const Json& parsed) {
    using E = nlohmann::json::parse_event_t;
    switch (event) {
      case E::object_start: frames_.push_back({false, "", 0}); break;
      case E::array_start: frames_.push_back({true, "", 0}); break;
      case E::object_end:
      case E::array_end:
        if (!frames_.empty()) frames_.pop_back();
        ElementDone();
        break;
      case E::key:
        if (!frames_.empty()) frames_.back().key = parsed.is_string() ? parsed.get<std::string>() : "";
        break;
      case E::value: ElementDone(); break;
    }
    return true;
  }
  // "lights[2].k1": the value being read when the parser stopped; "" at the top.
  std::string Dotted() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.is_array) {
        out += "[" + std::to_string(f.count) + "]";
      } else if (!f.key.empty()) {
        out += (out.empty() ? "" : ".") + f.key;
      }
    }
    return out;
  }

 private:
  struct Frame {
    bool is_array;
    std::string key;
    std::size_t count;
  };
  void ElementDone() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().count;
  }
  std::vector<Frame> frames_;
};

// The document; a syntax error or a number JSON allows but a double cannot hold (1e999) is an InputError naming
// the file and the field being read (nlohmann throws out_of_range for the latter, not parse_error).
Json ParseJson(const std::string& text, const std::filesystem::path& path) {
  JsonPath where;
  try {
    return Json::parse(text, [&where](int, nlohmann::json::parse_event_t event, Json& parsed) {
      return where.Event(event, parsed);
    });
  } catch (const nlohmann::json::out_of_range& e) {
    Bad(path, where.Dotted(), "number out of range (a double holds up to about 1.8e308)");
  } catch (const nlohmann::json::exception& e) {
    Bad(path, where.Dotted(), std::string("not JSON: ") + e.what());
  }
}

std::optional<Eigen::Vector3d> ReadVec(const Json& j, const char* key, const std::filesystem::path& path,
                                       const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  const Json& v = j[key];
  if (!v.is_array() || v.size() != 3) Bad(path, where + "." + key, "expected 3 numbers or null");
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number()) Bad(path, where + "." + key, "expected 3 numbers or null");
    out(i) = v[i].get<double>();
  }
  return out;
}

std::optional<double> ReadNum(const Json& j, const char* key, const std::filesystem::path& path,
                              const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  if (!j[key].is_number()) Bad(path, where + "." + key, "expected a number or null");
  return j[key].get<double>();
}

}  // namespace

std::vector<LightRecord> ReadLightsFile(const std::filesystem::path& path) {
  const Json j = ParseJson(ReadTextFile(path), path);
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string())
    Bad(path, "format", "missing (expected \"lightcap.lights/1\")");
  if (j["format"].get<std::string>() != kLightsFormat)
    Bad(path, "format", "'" + j["format"].get<std::string>() + "' is not " + kLightsFormat);
  if (!j.contains("lights") || !j["lights"].is_array()) Bad(path, "lights", "missing or not an array");
  std::vector<LightRecord> out;
  for (std::size_t i = 0; i < j["lights"].size(); ++i) {
    const Json& l = j["lights"][i];
    const std::string where = "lights[" + std::to_string(i) + "]";
    if (!l.is_object() || !l.contains("id") || !l["id"].is_string()) Bad(path, where + ".id", "missing");
    LightRecord r;
    r.id = l["id"].get<std::string>();
    r.status = l.contains("status") && l["status"].is_string() ? l["status"].get<std::string>() : "";
    r.position_m = ReadVec(l, "position_m", path, where);
    r.position_sigma_m = ReadVec(l, "position_sigma_m", path, where);
    r.direction = ReadVec(l, "direction", path, where);
    r.direction_sigma_deg = ReadNum(l, "direction_sigma_deg", path, where);
    r.k1 = ReadNum(l, "k1", path, where);
    r.k1_sigma = ReadNum(l, "k1_sigma", path, where);
    r.k2 = ReadNum(l, "k2", path, where);
    r.k2_sigma = ReadNum(l, "k2_sigma", path, where);
    r.cutoff_half_angle_deg = ReadNum(l, "cutoff_half_angle_deg", path, where);
    r.intensity_cd = ReadNum(l, "intensity_cd", path, where);
    r.intensity_sigma_cd = ReadNum(l, "intensity_sigma_cd", path, where);
    r.beam_angle_deg = ReadNum(l, "beam_angle_deg", path, where);
    r.beam_angle_sigma_deg = ReadNum(l, "beam_angle_sigma_deg", path, where);
    const double num_probes = ReadNum(l, "num_probes", path, where).value_or(0);
    if (!(num_probes >= 0 && num_probes <= 1e6) || num_probes != std::floor(num_probes))
      Bad(path, where + ".num_probes", "expected a count (an integer in [0, 1e6])");
    r.num_probes = static_cast<int>(num_probes);
    out.push_back(r);
  }
  return out;
}

}  // namespace lightcap::lights
