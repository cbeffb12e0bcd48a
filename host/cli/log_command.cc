// lightcap log dump: prints the records of a session log, one line each, and a summary.
#include <cstdio>
#include <string>

#include "common/base/error.h"
#include "common/wire/envelope.h"
#include "common/wire/record_log.h"
#include "host/cli/commands.h"
#include "proto/lightcap/v1/session.pb.h"

namespace lightcap::cli {
namespace {

std::string DescribeEnvelope(const v1::Envelope& e) {
  const v1::Header& h = e.header();
  std::string text = h.unit_id() + " #" + std::to_string(h.sequence()) + " t=" +
                     std::to_string(h.capture_timestamp_ns()) + " ";
  switch (e.payload_case()) {
    case v1::Envelope::kHello: return text + "hello camera=" + e.hello().camera_id();
    case v1::Envelope::kHeartbeat:
      return text + "heartbeat fps=" + std::to_string(e.heartbeat().stats().fps());
    case v1::Envelope::kFeatures:
      return text + "features markers=" + std::to_string(e.features().markers_size()) +
             (e.features().has_pattern()
                  ? " pattern=" + std::to_string(e.features().pattern().xy_size() / 2) + "pts"
                  : "");
    case v1::Envelope::kAck: return text + "ack " + std::to_string(e.ack().command_id());
    case v1::Envelope::kCommand: return text + "command " + std::to_string(e.command().command_id());
    case v1::Envelope::kReceipt:
      return text + "receipt through=" + std::to_string(e.receipt().through_sequence());
    case v1::Envelope::PAYLOAD_NOT_SET: break;
  }
  return text + "(no payload)";
}

int Dump(const std::string& path, long limit) {
  wire::RecordReader reader;
  std::string why;
  if (!reader.Open(path, &why)) throw InputError(why);
  std::string payload;
  long shown = 0;
  uint64_t undecodable = 0;
  while (reader.Next(&payload)) {
    v1::SessionRecord record;
    if (!record.ParseFromString(payload)) {
      ++undecodable;
      continue;
    }
    if (limit >= 0 && shown >= limit) continue;
    ++shown;
    std::string line = std::to_string(record.host_timestamp_ns()) + " ";
    switch (record.kind_case()) {
      case v1::SessionRecord::kEnvelope: line += DescribeEnvelope(record.envelope()); break;
      case v1::SessionRecord::kPhase:
        line += std::string("phase ") + v1::Phase_Name(record.phase().phase()) +
                (record.phase().begin() ? " begin" : " end");
        break;
      case v1::SessionRecord::kProbeCapture:
        line += "probe capture " + std::to_string(record.probe_capture().probe_index()) + " (" +
                std::to_string(record.probe_capture().image_files_size()) + " images)";
        break;
      case v1::SessionRecord::KIND_NOT_SET: line += "(empty record)"; break;
    }
    std::printf("%s\n", line.c_str());
  }
  std::printf("%s: %s, %llu undecodable\n", path.c_str(), reader.Summary().c_str(),
              static_cast<unsigned long long>(undecodable));
  return reader.stats().corrupt_records == 0 && undecodable == 0 ? 0 : 1;
}

}  // namespace

void RegisterLogCommand(CLI::App& app, CommandAction* action) {
  CLI::App* log = app.add_subcommand("log", "inspect session logs");
  log->require_subcommand(1);
  CLI::App* dump = log->add_subcommand("dump", "print the records of a session log and a summary");
  auto path = std::make_shared<std::string>();
  auto limit = std::make_shared<long>(-1);
  dump->add_option("LOG", *path, "session log file (.lclog)")->required();
  dump->add_option("--limit", *limit, "print at most N records (the summary counts all)");
  dump->callback([action, path, limit] { *action = [path, limit] { return Dump(*path, *limit); }; });
}

}  // namespace lightcap::cli
