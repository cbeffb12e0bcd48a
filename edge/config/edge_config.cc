// edge.yaml reading and the unit's CURVE key files (docs/edge.md "Configuration", "CURVE keys").
#include "edge/config/edge_config.h"

#include <cctype>
#include <charconv>

#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/net/curve.h"

namespace lightcap::edge {
namespace {

// An integer in [0, 2^63) (YamlNode::AsInt is 32-bit): CLOCK_REALTIME nanoseconds.
int64_t AsNonNegativeInt64(const YamlNode& node) {
  const std::string text = node.AsString();
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 0) {
    node.Fail("expected an integer >= 0 (ns since the Unix epoch), got '" + text + "'");
  }
  return value;
}

SourceConfig ReadSource(const YamlNode& node) {
  SourceConfig s;
  const std::size_t kind = node.Required("kind").AsChoice({"libcamera", "v4l2", "files", "synthetic", "pattern"});
  s.kind = static_cast<SourceKind>(kind);
  switch (s.kind) {
    case SourceKind::kLibcamera:
      node.CheckKeys({"kind", "camera", "width", "height", "fps", "chroma_siting"});
      s.camera = node.OptionalString("camera", "");
      if (auto siting = node.Optional("chroma_siting")) {
        s.chroma_siting = static_cast<ChromaSiting>(siting->AsChoice({"centre", "left", "top_left"}));
      }
      break;
    case SourceKind::kV4l2:
      node.CheckKeys({"kind", "device", "width", "height", "fps", "pixel_format"});
      s.device = node.Required("device").AsNonEmptyString();
      break;
    case SourceKind::kFiles:
      node.CheckKeys({"kind", "path", "fps", "frame_limit", "loop", "pixel_format"});
      s.path = node.Required("path").AsNonEmptyString();
      if (auto loop = node.Optional("loop")) s.loop = loop->AsBool();
      s.fps = 0.0;
      break;
    case SourceKind::kSynthetic:
      if (auto level = node.Optional("level")) {
        s.level = static_cast<SourceLevel>(level->AsChoice({"images", "features"}));
      }
      if (s.level == SourceLevel::kImages) {
        for (const char* key : {"speed", "time_origin_ns", "time_origin_file"}) {
          if (auto v = node.Optional(key)) v->Fail("only with level: features");
        }
        node.CheckKeys({"kind", "scenario", "camera", "level", "fps", "frame_limit", "start_frame", "pixel_format"});
      } else {
        for (const char* key : {"fps", "start_frame", "pixel_format"}) {
          if (auto v = node.Optional(key)) v->Fail("only with level: images (features are paced by speed)");
        }
        node.CheckKeys(
            {"kind", "scenario", "camera", "level", "speed", "time_origin_ns", "time_origin_file", "frame_limit"});
        if (auto speed = node.Optional("speed")) s.speed = speed->AsDoubleInRange(0.001, 10000.0);
        if (auto origin = node.Optional("time_origin_ns")) s.time_origin_ns = AsNonNegativeInt64(*origin);
        if (auto file = node.Optional("time_origin_file")) {
          if (s.time_origin_ns != 0) file->Fail("give time_origin_ns or time_origin_file, not both");
          s.time_origin_file = file->AsNonEmptyString();
        }
      }
      s.scenario = node.Required("scenario").AsNonEmptyString();
      s.camera = node.Required("camera").AsNonEmptyString();
      s.fps = 0.0;
      if (auto start = node.Optional("start_frame"))
        s.start_frame = static_cast<uint64_t>(start->AsIntInRange(0, 1 << 30));
      break;
    case SourceKind::kPattern:
      node.CheckKeys({"kind", "width", "height", "fps", "frame_limit", "pixel_format"});
      break;
  }
  if (auto w = node.Optional("width")) s.width = w->AsIntInRange(16, 16384);
  if (auto h = node.Optional("height")) s.height = h->AsIntInRange(16, 16384);
  if (auto fps = node.Optional("fps")) s.fps = fps->AsDoubleInRange(0.0, 1000.0);
  if (auto limit = node.Optional("frame_limit")) s.frame_limit = static_cast<uint64_t>(limit->AsIntInRange(0, 1 << 30));
  if (auto format = node.Optional("pixel_format"))
    s.pixel_format = static_cast<PixelFormat>(format->AsChoice({"nv12", "i420", "bgr"}));
  if (s.kind == SourceKind::kLibcamera || s.kind == SourceKind::kPattern) {
    if (s.width % 2 != 0 || s.height % 2 != 0) node.Fail("width and height must be even (NV12)");
  }
  return s;
}

std::filesystem::path Resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() || base.empty() ? path : base / path;
}

}  // namespace

EdgeConfig ParseEdgeConfig(const std::string& yaml_text, const std::string& file_name,
                           const std::filesystem::path& base_dir) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name);
  const YamlNode root = doc.Root();
  root.CheckKeys({"format", "unit_id", "camera_id", "mode", "processor", "detector", "source", "host", "delivery",
                  "frame_queue", "heartbeat_period_s"});
  EdgeConfig c;
  c.file = file_name;
  const YamlNode format = root.Required("format");
  if (format.AsString() != kEdgeConfigFormat) {
    format.Fail("expected '" + std::string(kEdgeConfigFormat) + "', got '" + format.AsString() + "'");
  }
  const YamlNode unit = root.Required("unit_id");
  c.unit_id = unit.AsNonEmptyString();
  for (char ch : c.unit_id) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-' && ch != '.') {
      unit.Fail("'" + c.unit_id + "' has a character other than letters, digits, '_', '-', '.'");
    }
  }
  c.camera_id = root.Has("camera_id") ? root.Required("camera_id").AsNonEmptyString() : c.unit_id;
  if (auto mode = root.Optional("mode")) {
    static constexpr v1::Mode kModes[] = {v1::MODE_IDLE, v1::MODE_CALIBRATION, v1::MODE_TRACKING};
    c.mode = kModes[mode->AsChoice({"idle", "calibration", "tracking"})];
  }
  if (auto processor = root.Optional("processor")) {
    c.processor = processor->AsChoice({"frame_info", "detector"}) == 0 ? "frame_info" : "detector";
  }
  if (c.processor == "detector") {
    const YamlNode detector = root.Required("detector");
    detector.CheckKeys({"studio", "yuv_matrix"});
    c.detector.studio = Resolve(base_dir, detector.Required("studio").AsNonEmptyString());
    if (auto m = detector.Optional("yuv_matrix")) {
      c.detector.yuv_matrix = static_cast<int>(m->AsChoice({"bt601_limited", "bt709_limited", "bt601_full"}));
    }
  } else if (root.Has("detector")) {
    root.Required("detector").Fail("only with processor: detector");
  }
  c.source = ReadSource(root.Required("source"));
  c.source.yuv_matrix = static_cast<YuvMatrix>(c.detector.yuv_matrix);
  if (c.source.kind == SourceKind::kSynthetic && c.source.level == SourceLevel::kFeatures &&
      c.processor != "frame_info") {
    const std::string why = "must be frame_info (the default) with source.level features: the source supplies them";
    root.Required("processor").Fail(why);
  }

  const YamlNode host = root.Required("host");
  host.CheckKeys({"endpoint", "curve"});
  const YamlNode endpoint = host.Required("endpoint");
  c.endpoint = endpoint.AsNonEmptyString();
  if (c.endpoint.rfind("tcp://", 0) != 0 && c.endpoint.rfind("ipc://", 0) != 0) {
    endpoint.Fail("expected a ZeroMQ endpoint such as tcp://studio-host:7700, got '" + c.endpoint + "'");
  }
  const YamlNode curve = host.Required("curve");
  if (curve.IsScalar()) {
    if (curve.AsString() != "none") curve.Fail("expected a map of key files, or 'none' (plaintext, development only)");
  } else {
    curve.CheckKeys({"secret_key_file", "public_key_file", "server_public_key_file"});
    c.curve = CurveKeyFiles{Resolve(base_dir, curve.Required("secret_key_file").AsNonEmptyString()),
                            Resolve(base_dir, curve.Required("public_key_file").AsNonEmptyString()),
                            Resolve(base_dir, curve.Required("server_public_key_file").AsNonEmptyString())};
  }
  if (auto delivery = root.Optional("delivery")) {
    delivery->CheckKeys({"resend_buffer_bytes", "resend_buffer_seconds", "reconnect_interval_ms", "drain_timeout_s"});
    DeliveryConfig& d = c.delivery;
    if (auto v = delivery->Optional("resend_buffer_bytes"))
      d.resend_buffer_bytes = static_cast<size_t>(v->AsIntInRange(0, 1 << 30));
    if (auto v = delivery->Optional("resend_buffer_seconds"))
      d.resend_buffer_seconds = v->AsDoubleInRange(0.1, 86400.0);
    if (auto v = delivery->Optional("reconnect_interval_ms")) d.reconnect_interval_ms = v->AsIntInRange(10, 60000);
    if (auto v = delivery->Optional("drain_timeout_s")) d.drain_timeout_s = v->AsDoubleInRange(0.0, 600.0);
  }
  if (auto q = root.Optional("frame_queue")) c.frame_queue = static_cast<size_t>(q->AsIntInRange(1, 64));
  if (auto h = root.Optional("heartbeat_period_s")) c.heartbeat_period_s = h->AsDoubleInRange(0.01, 3600.0);
  return c;
}

EdgeConfig LoadEdgeConfig(const std::filesystem::path& path) {
  return ParseEdgeConfig(ReadTextFile(path), path.string(), path.parent_path());
}

CurveKeys LoadCurveKeys(const CurveKeyFiles& files) {
  return {net::ReadCurveKey(files.secret_key_file, net::CurveKeyKind::kSecret),
          net::ReadCurveKey(files.public_key_file, net::CurveKeyKind::kPublic),
          net::ReadCurveKey(files.server_public_key_file, net::CurveKeyKind::kPublic)};
}

}  // namespace lightcap::edge
