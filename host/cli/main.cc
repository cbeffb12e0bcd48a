// lightcap: the host command line.
#include <cstdio>
#include <exception>
#include <string>

#include "common/base/error.h"

namespace {

int Run(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "version") {
    std::printf("lightcap %s\n", LIGHTCAP_VERSION);
    return 0;
  }
  std::fputs("usage: lightcap <command> [options]   (lightcap --help for the commands)\n", stderr);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const lightcap::InputError& e) {
    std::fprintf(stderr, "lightcap: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightcap: internal error: %s\n", e.what());
    return 3;
  }
}
