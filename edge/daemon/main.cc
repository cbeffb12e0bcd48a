// lightcap-edge: the daemon of one witness camera unit.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "common/base/error.h"
#include "edge/source/libcamera_source.h"

namespace {

constexpr const char* kUsage =
    "usage: lightcap-edge [--version] [--list-cameras]\n"
    "  --list-cameras   list the cameras libcamera sees on this unit\n"
    "  --version        print the version and exit\n";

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
