// CurveZMQ keys: making a keypair, writing it as key files, reading a key file strictly (docs/edge.md "CURVE keys").
//
// One key file holds one key as Z85 text (40 characters) and a newline. Shared by lightcap-edge (--make-keys, its
// edge.yaml keys), lightcap serve (the host's secret key), lightcap demo and the tests; the ZAP side is zap.h.
//
//   const net::CurveKeypair keys = net::WriteCurveKeypair("/etc/lightcap/keys/unit");  // unit.key (0600), unit.pub
//   const std::string secret = net::ReadCurveKey("keys/unit.key", net::CurveKeyKind::kSecret);
//
// Errors are InputErrors whose what() is one line naming the file:
//   "keys/unit.key:1: expected one 40-character Z85 CURVE key (make keys with lightcap-edge --make-keys)"
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace lightcap::net {

// Characters of a 32-byte CURVE key in Z85.
inline constexpr std::size_t kZ85KeyChars = 40;

// A CURVE keypair, both halves Z85 text of kZ85KeyChars characters.
struct CurveKeypair {
  std::string public_z85, secret_z85;
};

// A new random keypair (zmq_curve_keypair). InputError when this libzmq has no CURVE support.
CurveKeypair GenerateCurveKeypair();

// The public key that belongs to a Z85 secret key (zmq_curve_public). InputError when `secret_z85` is not a key.
std::string CurvePublicKey(const std::string& secret_z85);

// Writes a new keypair as "<prefix>.key" (the secret, mode 0600) and "<prefix>.pub" (0644), each the key and a
// newline, and returns it. Never overwrites: InputError "<file>: exists already; not overwriting a key" when either
// file exists (then nothing is written), and InputError naming the file with the system's reason when one cannot be
// written (then neither file is left behind). The secret key file is created 0600, never readable by others.
CurveKeypair WriteCurveKeypair(const std::filesystem::path& prefix);

enum class CurveKeyKind {
  kPublic,
  kSecret,  // also: the file must not be accessible by group or others
};

// Reads a key file: one Z85 CURVE key of kZ85KeyChars characters (trailing whitespace is fine). Returns the key.
// InputError, one line naming the file, when the file is missing or unreadable, is not one valid Z85 key, or (for a
// secret key) is accessible by group or others:
//   "<file>: cannot read the CURVE key file: No such file or directory"
//   "<file>: the secret key is accessible by group or others (chmod 600 it)"
//   "<file>:1: expected one 40-character Z85 CURVE key (make keys with lightcap-edge --make-keys)"
std::string ReadCurveKey(const std::filesystem::path& path, CurveKeyKind kind);

}  // namespace lightcap::net
