// lightcap check: validates a studio description and prints what it holds.
#include "host/cli/commands.h"

namespace lightcap::cli {

void RegisterCheckCommand(CLI::App& app, CommandAction* action) {}

}  // namespace lightcap::cli
