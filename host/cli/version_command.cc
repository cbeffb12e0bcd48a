// lightcap version.
#include <cstdio>

#include "host/cli/commands.h"

namespace lightcap::cli {

void RegisterVersionCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("version", "print the version");
  cmd->callback([action] {
    *action = [] {
      std::printf("lightcap %s\n", LIGHTCAP_VERSION);
      return 0;
    };
  });
}

}  // namespace lightcap::cli
