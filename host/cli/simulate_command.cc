// lightcap simulate: writes a simulated session folder from a scenario file (docs/cli.md, docs/formats.md).
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "common/base/error.h"
#include "host/cli/commands.h"
#include "host/cli/progress_line.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"

namespace lightcap::cli {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out;
  std::optional<uint64_t> seed;
  std::string level = "features";
  bool force = false;
};

int Run(const SimulateArgs& args) {
  const std::optional<session::SimulationLevel> level = session::SimulationLevelFromName(args.level);
  if (!level) throw InputError("--level: unknown level '" + args.level + "' (allowed: features, images)");
  sim::Scenario scenario = sim::LoadScenario(args.scenario);
  if (args.seed) scenario.seed = *args.seed;
  sim::SimulationOptions options;
  options.level = *level;
  options.replace_existing = args.force;
  ProgressLine line;
  const auto start = std::chrono::steady_clock::now();
  const sim::SimulationSummary summary =
      sim::WriteSession(scenario, options, args.out, [&](const sim::SimulationProgress& p) {
        if (p.total <= 1 && p.done == 0) return;  // quick stages of the features level: no line
        line.Update(std::string(p.stage), p.done, p.total);
      });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const std::string& w : summary.warnings) std::fprintf(stderr, "lightcap: warning: %s\n", w.c_str());
  std::printf("simulated session '%s' (seed %llu, level %s) in %s: %.2f s\n%s", scenario.name.c_str(),
              static_cast<unsigned long long>(scenario.seed), args.level.c_str(), args.out.c_str(), seconds,
              summary.ToText().c_str());
  return 0;
}

}  // namespace

void RegisterSimulateCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("simulate", "write a simulated session folder from a scenario file");
  auto args = std::make_shared<SimulateArgs>();
  cmd->add_option("SCENARIO", args->scenario, "scenario file (docs/formats.md, \"Scenario file\")")->required();
  cmd->add_option("--out", args->out, "session folder to write (must be empty or missing, unless --force)")->required();
  cmd->add_option("--seed", args->seed, "seed of the noise (overrides the scenario's)");
  cmd->add_option("--level", args->level, "features (default) or images");
  cmd->add_flag("--force", args->force, "replace the content of a non-empty --out folder");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
