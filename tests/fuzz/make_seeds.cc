// lightcap-fuzz-seeds DIR: writes the seed corpora of the fuzz targets (scripts/fuzz.sh runs it; nothing generated
// is committed): DIR/envelope/ one valid message of every payload kind and a few refused ones; DIR/record_log/
// session logs in the input format of tests/fuzz/record_log_input.h (valid records, a torn tail, a bad CRC, two
// files, no magic).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/wire/envelope.h"
#include "proto/lightcap/v1/session.pb.h"
#include "tests/fuzz/record_log_input.h"

namespace {

namespace fs = std::filesystem;
using lightcap::v1::Envelope;
namespace fuzz = lightcap::fuzz;

void Write(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "lightcap-fuzz-seeds: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

Envelope WithHeader(uint64_t sequence) {
  Envelope e;
  lightcap::wire::FillHeader("edge-w0", 0x1234567890abcdefull, sequence, 1700000000000000000, e.mutable_header());
  return e;
}

std::vector<Envelope> Envelopes() {
  std::vector<Envelope> out;
  Envelope hello = WithHeader(5);
  hello.mutable_hello()->set_camera_id("w0");
  hello.mutable_hello()->set_source_kind("synthetic");
  hello.mutable_hello()->set_nominal_fps(30);
  hello.mutable_hello()->add_abandoned()->set_first(2);
  hello.mutable_hello()->mutable_abandoned(0)->set_last(3);
  out.push_back(hello);
  Envelope beat = WithHeader(6);
  beat.mutable_heartbeat()->set_uptime_s(1.5);
  beat.mutable_heartbeat()->mutable_stats()->set_fps(29.9);
  beat.mutable_heartbeat()->mutable_stats()->set_frames_captured(45);
  out.push_back(beat);
  Envelope features = WithHeader(7);
  lightcap::v1::FeatureFrame* f = features.mutable_features();
  f->set_frame_index(44);
  f->mutable_image_size()->set_width(1920);
  f->mutable_image_size()->set_height(1080);
  f->set_exposure_us(10000);
  for (int i = 0; i < 3; ++i) {
    lightcap::v1::MarkerDetection* m = f->add_markers();
    m->set_color_class(i == 0 ? "red" : "blue");
    m->set_x(100.25 + i);
    m->set_y(200.5);
    m->set_area_px(80);
    m->set_quality(0.9);
    m->set_sigma_px(0.03);
  }
  lightcap::v1::PatternDetection* p = f->mutable_pattern();
  p->set_rows(2);
  p->set_cols(2);
  for (double v : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0}) p->add_xy(v);
  out.push_back(features);
  Envelope partial = features;
  partial.mutable_header()->set_sequence(8);
  partial.mutable_features()->mutable_pattern()->add_point_index(3);
  partial.mutable_features()->mutable_pattern()->add_point_index(0);
  partial.mutable_features()->mutable_pattern()->add_point_index(1);
  partial.mutable_features()->mutable_pattern()->add_point_index(2);
  out.push_back(partial);
  Envelope ack = WithHeader(9);
  ack.mutable_ack()->set_command_id(3);
  ack.mutable_ack()->set_error("set_exposure: exposure_us must be > 0 when not auto");
  out.push_back(ack);
  Envelope mode = WithHeader(1);
  mode.mutable_command()->set_command_id(1);
  mode.mutable_command()->mutable_set_mode()->set_mode(lightcap::v1::MODE_TRACKING);
  mode.mutable_command()->mutable_set_mode()->set_pattern_every_nth_frame(5);
  out.push_back(mode);
  Envelope thresholds = WithHeader(2);
  thresholds.mutable_command()->set_command_id(2);
  thresholds.mutable_command()->mutable_set_thresholds()->set_min_marker_area_px(12);
  thresholds.mutable_command()->mutable_set_thresholds()->set_max_marker_area_px(2000);
  thresholds.mutable_command()->mutable_set_thresholds()->set_min_marker_quality(0.5);
  out.push_back(thresholds);
  Envelope exposure = WithHeader(3);
  exposure.mutable_command()->set_command_id(3);
  exposure.mutable_command()->mutable_set_exposure()->set_exposure_us(5000);
  exposure.mutable_command()->mutable_set_exposure()->set_analogue_gain(2);
  out.push_back(exposure);
  Envelope receipt = WithHeader(4);
  receipt.mutable_receipt()->set_boot_id(0x1234567890abcdefull);
  receipt.mutable_receipt()->set_through_sequence(7);
  out.push_back(receipt);
  Envelope no_payload = WithHeader(10);  // refused: no_payload
  out.push_back(no_payload);
  Envelope odd = features;  // refused: invalid_payload (odd xy count)
  odd.mutable_features()->mutable_pattern()->add_xy(9.0);
  out.push_back(odd);
  return out;
}

std::string Framed(const std::vector<std::string>& payloads) {
  std::string out;
  for (const std::string& p : payloads) out += fuzz::Frame(p);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: lightcap-fuzz-seeds DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir / "envelope");
  fs::create_directories(dir / "record_log");
  const std::vector<Envelope> envelopes = Envelopes();
  std::vector<std::string> records;
  for (size_t i = 0; i < envelopes.size(); ++i) {
    Write(dir / "envelope" / ("seed_" + std::to_string(i)), envelopes[i].SerializeAsString());
    lightcap::v1::SessionRecord r;
    r.set_host_timestamp_ns(1700000000002000000 + static_cast<int64_t>(i));
    *r.mutable_envelope() = envelopes[i];
    records.push_back(r.SerializeAsString());
  }
  Write(dir / "envelope" / "seed_empty", "");
  lightcap::v1::SessionRecord phase;
  phase.mutable_phase()->set_phase(lightcap::v1::PHASE_PROBING);
  phase.mutable_phase()->set_begin(true);
  records.push_back(phase.SerializeAsString());
  lightcap::v1::SessionRecord capture;
  capture.mutable_probe_capture()->set_probe_index(2);
  capture.mutable_probe_capture()->add_image_files("probes/images/probe_0002.exr");
  records.push_back(capture.SerializeAsString());
  records.push_back("not a session record \xff\xff");  // CRC-valid, undecodable

  const std::string log = Framed(records);
  const auto seed = [&](const std::string& name, uint8_t flags, const std::string& content) {
    Write(dir / "record_log" / name, std::string(1, static_cast<char>(flags)) + content);
  };
  seed("valid", fuzz::kWithMagic | fuzz::kFixCrcs, log);
  seed("torn_tail", fuzz::kWithMagic, log.substr(0, log.size() - 5));
  std::string bad_crc = log;
  bad_crc[8 + 3] = static_cast<char>(bad_crc[8 + 3] ^ 0x40);  // inside the first payload
  seed("bad_crc", fuzz::kWithMagic, bad_crc);
  seed("two_files", fuzz::kWithMagic | fuzz::kFixCrcs | fuzz::kTwoFiles, log + log);
  seed("no_magic", 0, log);
  seed("magic_only", fuzz::kWithMagic, "");
  std::string bad_length = log;  // (no magic in `log`: the second header is right after the first record)
  const size_t second = 8 + records[0].size();
  for (size_t k = 0; k < 4; ++k) bad_length[second + k] = '\xff';  // a length no record has: resync past it
  seed("bad_length", fuzz::kWithMagic, bad_length);
  seed("garbage_tail", fuzz::kWithMagic, log + std::string(300, '\xa5'));
  std::printf("lightcap-fuzz-seeds: %zu envelope and 8 record-log seeds in %s\n", envelopes.size() + 1, dir.c_str());
  return 0;
}
