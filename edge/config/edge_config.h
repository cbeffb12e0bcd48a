// edge.yaml: the configuration of one lightcap-edge unit (docs/edge.md "Configuration"), read strictly.
//
//   const EdgeConfig config = LoadEdgeConfig("/etc/lightcap/edge.yaml");  // InputError "file:line: field: ..."
//   const CurveKeys keys = LoadCurveKeys(*config.curve);                   // InputError naming the key file
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "edge/source/frame_source.h"
#include "proto/lightcap/v1/wire.pb.h"

namespace lightcap::edge {

inline constexpr const char* kEdgeConfigFormat = "lightcap.edge/1";

// host.curve: the unit is the CURVE client (its own keypair) and authenticates the host by its public key.
// Relative paths are resolved against the folder of edge.yaml.
struct CurveKeyFiles {
  std::filesystem::path secret_key_file;         // the unit's secret key (Z85, 40 characters), mode 0600
  std::filesystem::path public_key_file;         // the unit's public key (Z85)
  std::filesystem::path server_public_key_file;  // the host's public key (Z85)
};

// The keys themselves, Z85 text (40 characters each).
struct CurveKeys {
  std::string secret_key, public_key, server_public_key;
};

struct DeliveryConfig {
  size_t resend_buffer_bytes = 8u << 20;  // features held for resending (sent or not, unreceipted)
  double resend_buffer_seconds = 30.0;    // ... and for at most this long
  int reconnect_interval_ms = 100;        // ZMQ_RECONNECT_IVL
  double drain_timeout_s = 2.0;           // at shutdown, wait this long for the host's last receipt
  int receipt_timeout_s = 0;              // reserved (0)
};

// `detector:` (processor: detector): where the rig's colour classes and the pattern come from.
struct DetectorConfig {
  std::filesystem::path studio;  // the studio description (docs/formats.md), relative to edge.yaml's folder
  int yuv_matrix = 0;            // edge::YuvMatrix of the stream: 0 bt601_limited, 1 bt709_limited, 2 bt601_full
};

struct EdgeConfig {
  std::string file;                      // as given, for messages
  std::string unit_id;                   // non-empty, [A-Za-z0-9_.-], the ZeroMQ routing id and Header.unit_id
  std::string camera_id;                 // camera id in the studio description
  v1::Mode mode = v1::MODE_TRACKING;     // initial mode (the host changes it with SetMode)
  std::string processor = "frame_info";  // frame_info | detector
  DetectorConfig detector;               // processor: detector only
  SourceConfig source;
  std::string endpoint;                // host endpoint, e.g. tcp://studio-host:7700
  std::optional<CurveKeyFiles> curve;  // nullopt only with `curve: none` (development; plaintext)
  DeliveryConfig delivery;
  size_t frame_queue = 2;  // frames waiting for the processor; more are dropped (oldest first)
  double heartbeat_period_s = 1.0;
};

// Reads and checks edge.yaml. InputError "edge.yaml:7: source.kind: unknown value 'usb' (allowed: ...)" on any
// problem, also for a missing file (with the system's reason).
EdgeConfig LoadEdgeConfig(const std::filesystem::path& path);
// The same from text; relative key paths resolve against base_dir.
EdgeConfig ParseEdgeConfig(const std::string& yaml_text, const std::string& file_name,
                           const std::filesystem::path& base_dir);

// Reads the three key files (net::ReadCurveKey, common/net/curve.h): each must hold one 40-character Z85 key (a
// trailing newline is fine); the secret key file must not be readable by group or others. InputError
// "keys/unit.key: ..." otherwise. The keys are made by net::WriteCurveKeypair (lightcap-edge --make-keys).
CurveKeys LoadCurveKeys(const CurveKeyFiles& files);

}  // namespace lightcap::edge
