// lightcap compare: the estimated lights of a simulated session against its truth, in the paper's table form.
#include <cstdio>
#include <memory>
#include <string>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "common/session/truth.h"
#include "host/cli/commands.h"
#include "host/lights/light_compare.h"
#include "host/lights/lights_file.h"

namespace lightcap::cli {
namespace {

struct CompareArgs {
  std::string session;
  std::string lights;  // default SESSION/out/lights.json
};

int Run(const CompareArgs& args) {
  const session::SessionPaths paths(args.session);
  if (!std::filesystem::exists(paths.TruthYaml()))
    throw InputError(paths.TruthYaml().string() + ": no truth (lightcap compare needs a simulated session)");
  const std::filesystem::path lights_path =
      args.lights.empty() ? paths.OutDir() / lights::kLightsFile : std::filesystem::path(args.lights);
  if (!std::filesystem::exists(lights_path))
    throw InputError(lights_path.string() + ": no lights (run lightcap estimate SESSION first)");
  const session::Truth truth = session::ReadTruth(paths.TruthYaml());
  const std::vector<lights::LightRecord> records = lights::ReadLightsFile(lights_path);
  const lights::LightComparison c = lights::CompareLights(records, truth);
  std::printf("%s", c.ToText().c_str());
  return c.missed == 0 && c.false_lights.empty() ? 0 : 1;
}

}  // namespace

void RegisterCompareCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("compare", "compare the estimated lights of a simulated session with its truth");
  auto args = std::make_shared<CompareArgs>();
  cmd->add_option("SESSION", args->session, "simulated session folder")->required();
  cmd->add_option("--lights", args->lights, "lights file (default SESSION/out/lights.json)");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
