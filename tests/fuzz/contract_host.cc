// The reader contract (tests/fuzz/reader_contract.h) for the host's readers (lightcap::host_files): lights.json,
// probe_poses.yaml, hand_eye.yaml, radiometric.yaml, serve.json, lightcap serve's control requests, probe images
// and the blob detector.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "common/camera/kannala_brandt.h"
#include "common/session/probe_files.h"
#include "host/import/session_import.h"
#include "host/lights/blob_detector.h"
#include "host/lights/lights_file.h"
#include "host/lights/probe_views.h"
#include "host/lights/radiometric.h"
#include "host/probe/probe_image.h"
#include "host/register/probe_registration.h"
#include "host/serve/control_client.h"
#include "host/serve/control_request.h"
#include "tests/fuzz/reader_contract.h"

namespace lightcap::fuzz {
namespace fs = std::filesystem;
namespace {

Verdict Opt(const std::optional<double>& v, const std::string& what) { return v ? Finite(*v, what) : ""; }
Verdict Opt(const std::optional<Eigen::Vector3d>& v, const std::string& what) { return v ? Finite(*v, what) : ""; }

// The first non-empty verdict.
Verdict First(std::initializer_list<Verdict> verdicts) {
  for (const Verdict& v : verdicts)
    if (!v.empty()) return v;
  return "";
}

Verdict PoseFinite(const Rigid3d& T, const std::string& what) {
  return First({Finite(T.rotation.coeffs(), what + " rotation"), Finite(T.translation, what + " translation")});
}

}  // namespace

Verdict CheckLights(std::string_view bytes) {
  const fs::path path = WriteScratch("lights.json", bytes);
  return RunReader("lights.json", [&] {
    for (const lights::LightRecord& r : lights::ReadLightsFile(path)) {
      const Verdict v = First({Opt(r.position_m, "position_m"), Opt(r.position_sigma_m, "position_sigma_m"),
                               Opt(r.direction, "direction"), Opt(r.direction_sigma_deg, "direction_sigma_deg"),
                               Opt(r.k1, "k1"), Opt(r.k1_sigma, "k1_sigma"), Opt(r.k2, "k2"),
                               Opt(r.k2_sigma, "k2_sigma"), Opt(r.cutoff_half_angle_deg, "cutoff_half_angle_deg"),
                               Opt(r.beam_angle_deg, "beam_angle_deg"), Opt(r.beam_angle_sigma_deg, "beam_angle_sigma"),
                               Opt(r.intensity_cd, "intensity_cd"), Opt(r.intensity_sigma_cd, "intensity_sigma_cd")});
      if (!v.empty()) return r.id + ": " + v;
      if (r.num_probes < 0) return r.id + ": a negative num_probes";
    }
    return Verdict();
  });
}

Verdict CheckProbePoses(std::string_view bytes) {
  const fs::path path = WriteScratch("probe_poses.yaml", bytes);
  return RunReader("probe_poses.yaml", [&] {
    for (const lights::ProbeView& view : lights::ReadProbePosesFile(path).views) {
      const Verdict v = First({PoseFinite(view.T_world_cam, "T_world_cam"), Finite(view.covariance, "covariance")});
      if (!v.empty()) return "probe " + std::to_string(view.probe_index) + ": " + v;
    }
    return Verdict();
  });
}

Verdict CheckHandEye(std::string_view bytes) {
  const fs::path path = WriteScratch("hand_eye.yaml", bytes);
  return RunReader("hand_eye.yaml", [&] {
    const reg::RigCamPrior prior = reg::ReadHandEyeFile(path);
    return First({PoseFinite(prior.T_rig_cam, "T_rig_cam"), Finite(prior.covariance, "covariance")});
  });
}

Verdict CheckRadiometric(std::string_view bytes) {
  const fs::path path = WriteScratch("radiometric.yaml", bytes);
  return RunReader("radiometric.yaml", [&] {
    const lights::RadiometricAlpha a = lights::ReadRadiometricFile(path);
    if (a.alpha_sigma < 0) return Verdict("a negative alpha_sigma");
    return First({Finite(a.alpha, "alpha"), Finite(a.alpha_sigma, "alpha_sigma")});
  });
}

Verdict CheckServeJson(std::string_view bytes) {
  const fs::path dir = ScratchDir() / "session";
  fs::create_directories(dir);
  const fs::path path = dir / "serve.json";
  fs::copy_file(WriteScratch("serve.json", bytes), path, fs::copy_options::overwrite_existing);
  return RunReader("serve.json", [&] {
    const std::string endpoint = serve::ControlEndpointOf(dir);
    (void)endpoint;
    return Verdict();
  });
}

// The request as lightcap serve reads it (host/serve/server.cc ReceiveControl and HandleControl): parsed, a JSON
// error is the reply {"ok": false, ...}; an accepted request then has every field HandleControl reads readable as
// the type it reads it as, which this repeats (nlohmann's getters throw or convert out of range otherwise).
Verdict CheckControlRequest(std::string_view bytes) {
  using json = nlohmann::json;
  json q;
  try {
    q = json::parse(bytes);
  } catch (const json::exception& e) {
    return "";  // refused by the server's own catch: "control request is not valid JSON"
  }
  const std::string problem = serve::ControlRequestProblem(q);
  if (!problem.empty())  // the reply's error: one line
    return problem.find('\n') == std::string::npos ? "" : "a refusal of more than one line: " + problem;
  try {
    const std::string op = q.value("op", "");
    if (op == "phase") {
      (void)q.value("phase", "");
      (void)q.value("action", "");
    } else if (op == "capture") {
      if (q.contains("probe_index") && q["probe_index"].is_number_unsigned()) {
        (void)q["probe_index"].get<uint32_t>();
        (void)q.value("capture_timestamp_ns", int64_t{0});
        (void)q.value("purpose", "lights");
        for (const auto& f : q.value("image_files", json::array())) (void)f.get<std::string>();
        for (const auto& t : q.value("exposure_times_s", json::array())) (void)t.get<double>();
      }
    } else if (op == "mode") {
      (void)q.value("mode", "");
      (void)q.value("unit", "");
      (void)q.value("pattern_every_nth_frame", 1u);
    }
  } catch (const std::exception& e) {
    return std::string("an accepted request whose fields do not read: ") + e.what();
  }
  ++AcceptedReads();
  return "";
}

namespace {

// A 190° Kannala–Brandt probe lens filling a w × h image (the equidistant θ = r/f with the circle touching the
// shorter side at 95°).
CameraIntrinsics FisheyeOf(int width, int height) {
  const double f = 0.5 * std::min(width, height) / (95.0 * 3.14159265358979323846 / 180.0);
  return CameraIntrinsics{KannalaBrandt{}, width, height, {f, f, 0.5 * (width - 1), 0.5 * (height - 1), 0, 0, 0, 0}};
}

// DetectBlobs on `hdr`, then blobs.yaml written and read back as `lightcap blobs` does: finite blobs that the
// blobs.yaml reader accepts.
Verdict DetectAndWrite(const cv::Mat& hdr, const cv::Mat& mask, const std::string& name) {
  const lights::BlobDetection d = lights::DetectBlobs(hdr, FisheyeOf(hdr.cols, hdr.rows), {}, mask, name);
  for (const session::ProbeBlob& b : d.blobs) {
    const Verdict v = First({Finite(b.centroid_px, "a blob centroid"), Finite(b.brightness_sum, "a blob's B"),
                             Finite(b.area_px, "a blob's area")});
    if (!v.empty()) return v;
    if (!(b.brightness_sum > 0) || !(b.area_px > 0)) return Verdict("a blob with B or area not > 0");
  }
  const Verdict v = First({Finite(d.background, "background"), Finite(d.robust_max, "robust max"),
                           Finite(d.threshold, "threshold")});
  if (!v.empty()) return v;
  session::ProbeBlobs blobs{"probe", {{0, d.blobs}}};
  try {
    (void)session::ParseProbeBlobs(session::ProbeBlobsToYaml(blobs), "blobs.yaml");
  } catch (const std::exception& e) {
    return std::string("blobs.yaml of the detection does not read back: ") + e.what();
  }
  return Verdict();
}

// The file name an image's bytes are read under: its format by its magic number, as a user's file would be named.
std::string ImageFileName(std::string_view b) {
  const auto starts = [&](const char* magic, size_t n) { return b.size() >= n && std::memcmp(b.data(), magic, n) == 0; };
  if (starts("\x76\x2f\x31\x01", 4)) return "probe.exr";
  if (starts("#?", 2)) return "probe.hdr";
  if (starts("\x89PNG", 4)) return "probe.png";
  if (starts("II*", 3) || starts("MM\0*", 4)) return "probe.tif";
  return "probe.jpg";
}

}  // namespace

Verdict CheckImage(std::string_view bytes) {
  const std::string name = ImageFileName(bytes);
  const fs::path path = WriteScratch(name, bytes);
  Verdict v = RunReader(name, [&] {
    const cv::Mat hdr = probe::ReadProbeImage(path);
    // Only small images go on to the detector (its cost grows with the pixels; its own target covers it).
    if (hdr.total() > 256 * 256) return Verdict();
    return DetectAndWrite(hdr, cv::Mat(), name);
  });
  if (!v.empty()) return "as an HDR probe image: " + v;
  v = RunReader(name, [&] {
    const cv::Mat ldr = probe::ReadBracketImage(path);
    if (ldr.type() != CV_8UC3 && ldr.type() != CV_16UC3) return Verdict("a bracket image of another type");
    return Verdict();
  });
  return v.empty() ? "" : "as a bracket exposure: " + v;
}

// Bytes as pixels: byte 0 and 1 give the size (8 … 71 each), byte 2 bit 0 a saturation mask; then float32 B G R
// values, repeated to fill the image (any bit pattern: NaN, ±inf, negative, subnormal).
Verdict CheckBlobPixels(std::string_view bytes) {
  if (bytes.size() < 3) return "";
  const int width = 8 + static_cast<unsigned char>(bytes[0]) % 64;
  const int height = 8 + static_cast<unsigned char>(bytes[1]) % 64;
  const bool with_mask = (bytes[2] & 1) != 0;
  const std::string_view raw = bytes.substr(3);
  cv::Mat hdr(height, width, CV_32FC3, cv::Scalar::all(0));
  if (raw.size() >= sizeof(float)) {
    const size_t n = raw.size() / sizeof(float);
    float* p = hdr.ptr<float>();
    for (size_t i = 0; i < hdr.total() * 3; ++i) std::memcpy(&p[i], raw.data() + (i % n) * sizeof(float), sizeof(float));
  }
  cv::Mat mask;
  if (with_mask) {
    mask = cv::Mat(height, width, CV_8UC1, cv::Scalar(0));
    for (size_t i = 0; i < mask.total() && i < raw.size(); ++i) mask.data[i] = raw[i] & 0x80 ? 255 : 0;
  }
  return RunReader("pixels", [&] { return DetectAndWrite(hdr, mask, "pixels"); });
}

// An OpenCV multiview detection file as `lightcap import --opencv-multiview` reads it (the file name by its first
// byte, as calibration files; a 2 x 3 pattern, 6 points a frame, so that valid frames are within the fuzzer's
// reach): accepted, every frame has the pattern's points, finite; or an InputError naming the file. (No writer: the
// format is OpenCV's, lightcap only reads it.)
Verdict CheckMultiview(std::string_view bytes) {
  const size_t at = bytes.find_first_not_of(" \t\r\n");
  const char c = at == std::string_view::npos ? ' ' : bytes[at];
  const std::string name = std::string("cam") + (c == '<' ? ".xml" : c == '{' ? ".json" : ".yaml");
  const fs::path path = WriteScratch(name, bytes);
  CalibrationPattern pattern;
  pattern.rows = 2;
  pattern.cols = 3;
  pattern.spacing_m = 0.02;
  pattern.circle_diameter_m = 0.01;
  return RunReader(name, [&] {
    const std::vector<import::ImportedCamera> cams = import::ReadOpenCvMultiview({{"c0", path}}, pattern, 640, 480);
    if (cams.size() != 1) return Verdict("not one camera");
    if (cams[0].NumFound() == 0) return Verdict("a file without a frame accepted");
    for (const PatternDetection& d : cams[0].views) {
      if (!d.found) return Verdict("a view of the only camera without its frame");
      if (d.image_points.size() != 6 || d.point_ids.size() != 6) return Verdict("a frame without the pattern's 6 points");
      for (const Eigen::Vector2d& p : d.image_points)
        if (!p.allFinite()) return Verdict("a point is not finite");
    }
    return Verdict();
  });
}

}  // namespace lightcap::fuzz
