// lightcap report: SESSION/out/report.html, one self-contained page about the session's lights (docs/report.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/io/text_file.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"
#include "host/lights/lights_file.h"
#include "host/report/light_report.h"
#include "host/report/report_inputs.h"

namespace lightcap::cli {
namespace {

struct ReportArgs {
  std::string session;
  std::string lights;  // default SESSION/out/lights.json
  std::string out;     // default SESSION/out/report.html
};

int Run(const ReportArgs& args) {
  const session::SessionPaths paths(args.session);
  const std::filesystem::path lights_path =
      args.lights.empty() ? paths.OutDir() / lights::kLightsFile : std::filesystem::path(args.lights);
  const std::filesystem::path out =
      args.out.empty() ? paths.OutDir() / report::kReportFile : std::filesystem::path(args.out);
  const report::LightReport r = report::BuildLightReport(report::ReadReportInputs(args.session, lights_path));
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  WriteTextFileAtomically(out, r.html);
  std::printf("report: %s: %s\n", out.string().c_str(), report::ReportSummaryLine(r).c_str());
  return 0;
}

}  // namespace

void RegisterReportCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd =
      app.add_subcommand("report", "write SESSION/out/report.html: calibration, lights, fall-off, floor illuminance");
  auto args = std::make_shared<ReportArgs>();
  cmd->add_option("SESSION", args->session, "session folder")->required();
  cmd->add_option("--lights", args->lights, "lights file (default SESSION/out/lights.json)");
  cmd->add_option("--out", args->out, "output file (default SESSION/out/report.html)");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
