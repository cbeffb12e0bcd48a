// lightcap-edge: the daemon of one witness camera unit (docs/edge.md).
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "common/base/error.h"
#include "common/net/curve.h"
#include "edge/config/edge_config.h"
#include "edge/daemon/linked_sources.h"
#include "edge/daemon/processor_factory.h"
#include "edge/daemon/unit.h"
#include "edge/source/frame_source.h"
#include "edge/source/libcamera_source.h"
#include "edge/source/source_registry.h"

namespace {

constexpr const char* kUsage =
    "usage: lightcap-edge --config edge.yaml | --list-cameras | --make-keys PREFIX | --version\n"
    "  --config FILE      run the unit as FILE says (docs/edge.md); SIGTERM/SIGINT stop it cleanly\n"
    "  --list-cameras     list the cameras libcamera sees on this unit\n"
    "  --make-keys PREFIX write a new CURVE keypair: PREFIX.key (secret, mode 0600) and PREFIX.pub\n"
    "  --version          print the version and exit\n";

std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop.store(true); }

int RunConfig(const std::string& path) {
  using namespace lightcap::edge;
  const EdgeConfig config = LoadEdgeConfig(path);  // InputError → one line, exit 2
  std::optional<CurveKeys> keys;
  if (config.curve) keys = LoadCurveKeys(*config.curve);
  RegisterLinkedFrameSources();
  if (!HasSourceKind(config.source.kind)) {
    throw lightcap::InputError(config.file + ": " + UnavailableSourceKindMessage(config.source.kind));
  }
  std::string why;
  std::unique_ptr<FrameProcessor> processor = MakeFrameProcessor(config, &why);
  if (!processor) throw lightcap::InputError(why);
  std::unique_ptr<FrameSource> source = OpenFrameSource(config.source, &why);
  if (!source) throw lightcap::InputError(config.file + ": source: " + why);

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  signal(SIGPIPE, SIG_IGN);

  const UnitResult result = RunUnit(config, keys, std::move(source), std::move(processor), g_stop);
  std::fprintf(stderr, "lightcap-edge: %s\n", result.summary.c_str());
  return result.exit_code;
}

int Run(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string arg = argv[1];
  if (arg == "--version") {
    std::printf("lightcap-edge %s\n", LIGHTCAP_VERSION);
    return 0;
  }
  if (arg == "--list-cameras") {
    const lightcap::edge::LibcameraProbe probe = lightcap::edge::ProbeLibcamera();
    std::printf("%s\n", lightcap::edge::DescribeLibcameraProbe(probe).c_str());
    return probe.manager_started ? 0 : 1;
  }
  if (arg == "--help" || arg == "-h") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if ((arg == "--config" || arg == "--make-keys") && argc != 3) {
    std::fprintf(stderr, "lightcap-edge: %s needs one argument\n%s", arg.c_str(), kUsage);
    return 2;
  }
  if (arg == "--config") return RunConfig(argv[2]);
  if (arg == "--make-keys") {
    lightcap::net::WriteCurveKeypair(argv[2]);
    std::printf("lightcap-edge: wrote %s.key (secret, 0600) and %s.pub\n", argv[2], argv[2]);
    return 0;
  }
  std::fprintf(stderr, "lightcap-edge: unknown option '%s'\n%s", arg.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const lightcap::InputError& e) {
    std::fprintf(stderr, "lightcap-edge: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightcap-edge: internal error: %s\n", e.what());
    return 3;
  }
}
