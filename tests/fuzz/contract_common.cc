// The reader contract (tests/fuzz/reader_contract.h) for the readers in common/: the studio, the session folder's
// files and the calibration files.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>
#include <fstream>
#include <system_error>

#include "common/io/calibration_file.h"
#include "common/io/text_file.h"
#include "common/session/handeye_files.h"
#include "common/session/probe_files.h"
#include "common/session/response_file.h"
#include "common/session/session_folder.h"
#include "common/session/truth.h"
#include "common/studio/studio_yaml.h"
#include "tests/fuzz/reader_contract.h"

namespace lightcap::fuzz {
namespace fs = std::filesystem;

const fs::path& ScratchDir() {
  static const fs::path dir = [] {
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = base / ("lightcap-fuzz-readers-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return dir;
}

fs::path WriteScratch(const std::string& file_name, std::string_view bytes) {
  const fs::path path = ScratchDir() / file_name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  return path;
}

Verdict CheckInputErrorMessage(const std::string& message, const std::string& file) {
  if (message.empty()) return "an InputError with an empty message";
  if (message.find('\n') != std::string::npos) return "an InputError of more than one line: " + message;
  if (message.find(file) == std::string::npos) return "an InputError that does not name " + file + ": " + message;
  return "";
}

namespace {

// The tokens of a writer's text: runs of characters other than blanks and YAML/JSON punctuation.
std::vector<std::string> Tokens(const std::string& text) {
  std::vector<std::string> out;
  std::string token;
  for (const char c : text) {
    if (std::strchr(" \t\r\n,[]{}:", c) != nullptr) {
      if (!token.empty()) out.push_back(std::move(token));
      token.clear();
    } else {
      token += c;
    }
  }
  if (!token.empty()) out.push_back(std::move(token));
  return out;
}

bool AsNumber(const std::string& token, double* v) {
  char* end = nullptr;
  *v = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0';
}

}  // namespace

bool SameText(const std::string& a, const std::string& b, std::string* first_difference) {
  if (a == b) return true;
  const std::vector<std::string> ta = Tokens(a), tb = Tokens(b);
  for (size_t i = 0; i < std::max(ta.size(), tb.size()); ++i) {
    const std::string x = i < ta.size() ? ta[i] : "(end)", y = i < tb.size() ? tb[i] : "(end)";
    double u = 0, v = 0;
    const bool same = x == y || (AsNumber(x, &u) && AsNumber(y, &v) &&
                                 std::abs(u - v) <= 16 * std::numeric_limits<double>::epsilon() *
                                                        std::max({1.0, std::abs(u), std::abs(v)}));
    if (!same) {
      *first_difference = "token " + std::to_string(i) + " from '" + x + "' to '" + y + "'";
      return false;
    }
  }
  return true;
}

namespace {

// A reader of text with a "ToYaml" writer: read, write, and the round trip of what was written.
template <typename Parse, typename ToYaml>
Verdict TextReader(std::string_view bytes, const std::string& file, Parse parse, ToYaml to_yaml) {
  return RunReader(file, [&] {
    const std::string first = to_yaml(parse(std::string(bytes), file));
    return RoundTrip(first, [&](const std::string& text) { return parse(text, file); }, to_yaml);
  });
}

}  // namespace

Verdict CheckStudio(std::string_view bytes) {
  return TextReader(bytes, "studio.yaml", ParseStudio, StudioToYaml);
}

Verdict CheckSession(std::string_view bytes) {
  return TextReader(bytes, "session.yaml", session::ParseSessionInfo, session::SessionInfoToYaml);
}

Verdict CheckTruth(std::string_view bytes) {
  return TextReader(bytes, "truth.yaml", session::ParseTruth, session::TruthToYaml);
}

Verdict CheckCaptures(std::string_view bytes) {
  return TextReader(bytes, "captures.yaml", session::ParseProbeCaptures, session::ProbeCapturesToYaml);
}

Verdict CheckBlobs(std::string_view bytes) {
  return TextReader(bytes, "blobs.yaml", session::ParseProbeBlobs, session::ProbeBlobsToYaml);
}

Verdict CheckResponse(std::string_view bytes) {
  return TextReader(bytes, "response.yaml", session::ParseProbeResponse, session::ProbeResponseToYaml);
}

Verdict CheckHandEyePoints(std::string_view bytes) {
  const auto parse = [](const std::string& text, const std::string& file) {
    return session::ParseHandEyePoints(text, file, /*num_pattern_points=*/44);  // the default 4 × 11 grid
  };
  return TextReader(bytes, "handeye_points.yaml", parse, session::HandEyePointsToYaml);
}

namespace {

// The file name OpenCV's FileStorage would read `bytes` as: it decides by content for .yaml/.json/.xml alike,
// lightcap by the extension too; the first non-blank byte decides here, so every seed is a real file.
std::string CalibrationFileName(std::string_view bytes, const char* stem) {
  const size_t at = bytes.find_first_not_of(" \t\r\n");
  const char c = at == std::string_view::npos ? ' ' : bytes[at];
  return std::string(stem) + (c == '<' ? ".xml" : c == '{' ? ".json" : ".yaml");
}

}  // namespace

Verdict CheckCalibration(std::string_view bytes) {
  const std::string name = CalibrationFileName(bytes, "calibration");
  const fs::path path = WriteScratch(name, bytes);
  Verdict v = RunReader(name, [&] {
    const MultiCameraCalibration c = ReadCalibrationFile(path);
    WriteCalibrationFile(c, ScratchDir() / "written.yaml");
    const std::string first = ReadTextFile(ScratchDir() / "written.yaml");
    return RoundTrip(
        first, [&](const std::string& text) { return ReadCalibrationFile(WriteScratch("again.yaml", text)); },
        [&](const MultiCameraCalibration& again) {
          WriteCalibrationFile(again, ScratchDir() / "written.yaml");
          return ReadTextFile(ScratchDir() / "written.yaml");
        });
  });
  if (!v.empty()) return "lightcap layout: " + v;
  v = RunReader(name, [&] {
    const OpenCvCameraCalibration c = ReadOpenCvCalibrationFile(path);
    WriteOpenCvCalibrationFile(c, ScratchDir() / "written.yaml");
    const std::string first = ReadTextFile(ScratchDir() / "written.yaml");
    return RoundTrip(
        first, [&](const std::string& text) { return ReadOpenCvCalibrationFile(WriteScratch("again.yaml", text)); },
        [&](const OpenCvCameraCalibration& again) {
          WriteOpenCvCalibrationFile(again, ScratchDir() / "written.yaml");
          return ReadTextFile(ScratchDir() / "written.yaml");
        });
  });
  return v.empty() ? "" : "OpenCV layout: " + v;
}

}  // namespace lightcap::fuzz
