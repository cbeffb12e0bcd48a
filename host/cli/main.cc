// lightcap: the host command line (docs/cli.md). Every error leaves as one line and a non-zero exit code.
#include <cstdio>
#include <exception>
#include <string>

#include "common/base/error.h"
#include "host/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"lightcap: measure the lights of a studio (docs/cli.md)", "lightcap"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("lightcap ") + LIGHTCAP_VERSION);
  lightcap::cli::CommandAction action;
  lightcap::cli::RegisterVersionCommand(app, &action);
  lightcap::cli::RegisterCheckCommand(app, &action);
  lightcap::cli::RegisterLogCommand(app, &action);
  lightcap::cli::RegisterSimulateCommand(app, &action);
  lightcap::cli::RegisterCalibrateCommand(app, &action);
  lightcap::cli::RegisterIntrinsicsCommand(app, &action);
  lightcap::cli::RegisterImportCommand(app, &action);
  lightcap::cli::RegisterRegisterCommand(app, &action);
  lightcap::cli::RegisterHandEyeCommand(app, &action);
  lightcap::cli::RegisterEstimateCommand(app, &action);
  lightcap::cli::RegisterCompareCommand(app, &action);
  lightcap::cli::RegisterRadiometricCommand(app, &action);
  lightcap::cli::RegisterBlobsCommand(app, &action);
  lightcap::cli::RegisterExportCommand(app, &action);
  lightcap::cli::RegisterReportCommand(app, &action);
  lightcap::cli::RegisterRunCommand(app, &action);
  lightcap::cli::RegisterProbeCommand(app, &action);
  lightcap::cli::RegisterServeCommand(app, &action);
  lightcap::cli::RegisterDemoCommand(app, &action);
  lightcap::cli::RegisterReplayCommand(app, &action);
  lightcap::cli::RegisterRenderCheckCommand(app, &action);
  bool known = argc < 2 || argv[1][0] == '-';
  for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
  if (!known) {
    std::fprintf(stderr, "lightcap: unknown command '%s' (lightcap --help lists the commands)\n", argv[1]);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "lightcap: %s (lightcap --help lists the commands)\n", e.what());
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const lightcap::InputError& e) {
    std::fprintf(stderr, "lightcap: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lightcap: internal error: %s\n", e.what());
    return 3;
  }
}
