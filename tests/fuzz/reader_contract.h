// The contract every reader of a file, image or request lightcap takes from a user or a unit must keep
// (docs/fuzzing.md), and one check function per reader that runs it on arbitrary bytes.
//
// A reader given any bytes either
//   - returns a value with no NaN or infinity in it, which (where the format has a writer) writes back to a text
//     the reader accepts again and that writes back to the same text (a fixed point after one round), or
//   - throws lightcap::InputError whose what() is one non-empty line naming the file it was given;
// never another exception type, a crash, undefined behaviour, a hang or unbounded memory (the last three are the
// fuzzer's -timeout and -rss_limit_mb, and ASan/UBSan in the fuzz build).
//
// Each Check* returns "" when the contract held and otherwise one line saying what broke. The libFuzzer targets
// (tests/fuzz/reader_fuzz.cc) abort on a non-empty verdict; reader_contract_test.cc runs every committed seed
// (tests/fuzz/corpus/) through every Check*, so the contract holds in the ordinary test run too.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include "common/base/error.h"

namespace lightcap::fuzz {

using Verdict = std::string;

// A folder of this process's own (under /dev/shm when there), made on first use and removed at exit.
const std::filesystem::path& ScratchDir();
// Writes `bytes` to ScratchDir()/file_name and returns that path.
std::filesystem::path WriteScratch(const std::string& file_name, std::string_view bytes);

// The verdict on an InputError's message: one non-empty line that names `file`.
Verdict CheckInputErrorMessage(const std::string& message, const std::string& file);

// How many reads (RunReader calls) returned a value instead of throwing, in this process: the contract test
// checks with it that the seeds made from real outputs are read, not only refused cleanly.
inline long long& AcceptedReads() {
  static long long n = 0;
  return n;
}

// Runs `read` (which returns a Verdict on what it read); an InputError is judged by CheckInputErrorMessage,
// any other exception breaks the contract.
template <typename Read>
Verdict RunReader(const std::string& file, Read&& read) {
  try {
    Verdict v = read();
    ++AcceptedReads();
    return v;
  } catch (const InputError& e) {
    return CheckInputErrorMessage(e.what(), file);
  } catch (const std::exception& e) {
    return std::string("not an InputError but ") + typeid(e).name() + ": " + e.what();
  } catch (...) {
    return "an exception that is not a std::exception";
  }
}

// "" when every coefficient is finite, else "<what> is not finite".
template <typename Derived>
Verdict Finite(const Eigen::DenseBase<Derived>& m, const std::string& what) {
  return m.allFinite() ? "" : what + " is not finite";
}
inline Verdict Finite(double v, const std::string& what) { return std::isfinite(v) ? "" : what + " is not finite"; }

// Whether two writer texts say the same: equal, or equal token by token where the numbers may differ by a few ulps
// of max(1, |a|, |b|) (16·ε): readers re-normalise rotations to the pose invariant (studio.h), which moves matrix
// entries (≤ 1 in magnitude) and what is computed from them by a few ulps per round.
bool SameText(const std::string& a, const std::string& b, std::string* first_difference);

// The round trip of a reader with a writer: `write(read(text))` must read again, and write to the same text
// (SameText).
template <typename Read, typename Write>
Verdict RoundTrip(const std::string& first_text, Read&& read, Write&& write) {
  std::string again;
  try {
    again = write(read(first_text));
  } catch (const std::exception& e) {
    return std::string("what the writer wrote back is refused: ") + e.what();
  }
  std::string difference;
  if (SameText(first_text, again, &difference)) return "";
  return "the round trip is not a fixed point: writing what was read back changes " + difference;
}

// One check per reader (the name is its fuzz target's, lightcap-fuzz-<name>, and its corpus folder's).
// common/: studio.yaml, session.yaml, truth.yaml, captures.yaml, blobs.yaml, response.yaml, handeye_points.yaml,
// calibration files (lightcap's and OpenCV's layout; YAML, JSON or XML by the first byte as OpenCV decides).
Verdict CheckStudio(std::string_view bytes);
Verdict CheckSession(std::string_view bytes);
Verdict CheckTruth(std::string_view bytes);
Verdict CheckCaptures(std::string_view bytes);
Verdict CheckBlobs(std::string_view bytes);
Verdict CheckResponse(std::string_view bytes);
Verdict CheckHandEyePoints(std::string_view bytes);
Verdict CheckCalibration(std::string_view bytes);
// host/ (lightcap::host_files): lights.json, probe_poses.yaml, hand_eye.yaml, radiometric.yaml, serve.json,
// a control request of lightcap serve; an image file (.exr/.hdr/.png/... by its magic) as the blobs step reads it;
// the blob detector on raw pixels (NaN, infinities and negative values included).
Verdict CheckLights(std::string_view bytes);
Verdict CheckProbePoses(std::string_view bytes);
Verdict CheckHandEye(std::string_view bytes);
Verdict CheckRadiometric(std::string_view bytes);
Verdict CheckServeJson(std::string_view bytes);
Verdict CheckControlRequest(std::string_view bytes);
Verdict CheckImage(std::string_view bytes);
Verdict CheckBlobPixels(std::string_view bytes);
// host/import: an OpenCV multiview detection file (lightcap import).
Verdict CheckMultiview(std::string_view bytes);
// sim/: a scenario file. edge/: edge.yaml.
Verdict CheckScenario(std::string_view bytes);
Verdict CheckEdgeConfig(std::string_view bytes);

}  // namespace lightcap::fuzz
