// The lightcap subcommands: each file registers one command family on the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace lightcap::cli {

// What a registered command runs after parsing; returns the process exit code (docs/cli.md).
using CommandAction = std::function<int()>;

// Registers `version` / `check` / `log dump` ...; *action is set to the chosen command's body.
void RegisterVersionCommand(CLI::App& app, CommandAction* action);
void RegisterCheckCommand(CLI::App& app, CommandAction* action);
void RegisterLogCommand(CLI::App& app, CommandAction* action);
void RegisterSimulateCommand(CLI::App& app, CommandAction* action);
void RegisterCalibrateCommand(CLI::App& app, CommandAction* action);
void RegisterIntrinsicsCommand(CLI::App& app, CommandAction* action);
void RegisterImportCommand(CLI::App& app, CommandAction* action);
void RegisterRegisterCommand(CLI::App& app, CommandAction* action);
void RegisterHandEyeCommand(CLI::App& app, CommandAction* action);
void RegisterEstimateCommand(CLI::App& app, CommandAction* action);
void RegisterCompareCommand(CLI::App& app, CommandAction* action);
void RegisterRadiometricCommand(CLI::App& app, CommandAction* action);
void RegisterBlobsCommand(CLI::App& app, CommandAction* action);
void RegisterExportCommand(CLI::App& app, CommandAction* action);
void RegisterReportCommand(CLI::App& app, CommandAction* action);
void RegisterRunCommand(CLI::App& app, CommandAction* action);
void RegisterProbeCommand(CLI::App& app, CommandAction* action);
void RegisterServeCommand(CLI::App& app, CommandAction* action);  // serve and ctl
void RegisterDemoCommand(CLI::App& app, CommandAction* action);
void RegisterReplayCommand(CLI::App& app, CommandAction* action);
void RegisterRenderCheckCommand(CLI::App& app, CommandAction* action);

}  // namespace lightcap::cli
