// CurveZMQ keypairs and key files (see curve.h).
#include "common/net/curve.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zmq.h>

#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <system_error>

#include "common/base/error.h"
#include "common/io/text_file.h"

namespace lightcap::net {
namespace {

// 40 characters of Z85 (zmq_z85_decode checks the alphabet), none of them a NUL that would cut the key short.
bool IsZ85CurveKey(const std::string& text) {
  uint8_t decoded[32];
  return text.size() == kZ85KeyChars && text.find('\0') == std::string::npos &&
         zmq_z85_decode(decoded, text.c_str()) != nullptr;
}

[[noreturn]] void Fail(const std::filesystem::path& path, int line, const std::string& problem) {
  throw InputError(InputLocation{path.string(), line, ""}, problem);
}

// Creates `path` (which must not exist) with exactly `mode` and writes `text`; on failure nothing is left.
void WriteNewFile(const std::filesystem::path& path, const std::string& text, mode_t mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);  // mode & ~umask
  if (fd < 0) {
    if (errno == EEXIST) Fail(path, 0, "exists already; not overwriting a key");
    Fail(path, 0, std::string("cannot write the key file: ") + std::strerror(errno));
  }
  int err = ::fchmod(fd, mode) == 0 ? 0 : errno;  // the umask may have taken bits of a public key's 0644
  for (std::size_t done = 0; err == 0 && done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno != EINTR) err = errno;
    if (n > 0) done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(path.c_str());
    Fail(path, 0, std::string("cannot write the key file: ") + std::strerror(err));
  }
}

}  // namespace

CurveKeypair GenerateCurveKeypair() {
  char public_key[kZ85KeyChars + 1], secret_key[kZ85KeyChars + 1];
  if (zmq_curve_keypair(public_key, secret_key) != 0) {
    throw InputError("zmq_curve_keypair failed: this libzmq has no CURVE support (built without libsodium)");
  }
  return {public_key, secret_key};
}

std::string CurvePublicKey(const std::string& secret_z85) {
  if (!IsZ85CurveKey(secret_z85)) throw InputError("not a 40-character Z85 CURVE secret key");
  char public_key[kZ85KeyChars + 1];
  if (zmq_curve_public(public_key, secret_z85.c_str()) != 0) {
    throw InputError(std::string("zmq_curve_public failed: ") + zmq_strerror(zmq_errno()));
  }
  return public_key;
}

CurveKeypair WriteCurveKeypair(const std::filesystem::path& prefix) {
  const std::filesystem::path secret_path = prefix.string() + ".key", public_path = prefix.string() + ".pub";
  for (const std::filesystem::path& path : {secret_path, public_path}) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) Fail(path, 0, "exists already; not overwriting a key");
  }
  const CurveKeypair keys = GenerateCurveKeypair();
  WriteNewFile(secret_path, keys.secret_z85 + "\n", 0600);
  try {
    WriteNewFile(public_path, keys.public_z85 + "\n", 0644);
  } catch (const InputError&) {
    ::unlink(secret_path.c_str());  // half a keypair is no use
    throw;
  }
  return keys;
}

std::string ReadCurveKey(const std::filesystem::path& path, CurveKeyKind kind) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    Fail(path, 0, std::string("cannot read the CURVE key file: ") + std::strerror(errno));
  }
  if (kind == CurveKeyKind::kSecret && (st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    Fail(path, 0, "the secret key is accessible by group or others (chmod 600 it)");
  }
  std::string text = ReadTextFile(path);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (!IsZ85CurveKey(text)) {
    Fail(path, 1, "expected one 40-character Z85 CURVE key (make keys with lightcap-edge --make-keys)");
  }
  return text;
}

}  // namespace lightcap::net
