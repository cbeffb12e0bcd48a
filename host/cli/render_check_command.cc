// lightcap render-check: the exported lights rendered in Blender 3.4 (Cycles), against the truth lamps and
// lightcap's own illuminance model (docs/exports.md "Render check in Blender").
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "host/cli/child_process.h"
#include "host/cli/commands.h"
#include "host/render_check/render_check.h"

namespace lightcap::cli {
namespace {

// The bounds of a passing check (exit 0): the importer reproduces every light to well below what a render shows
// (1 mm, 0.1°), and the floor it renders is within 3 % of lightcap's model of that file at every sampled point.
constexpr double kMaxPositionErrorM = 1e-3, kMaxAngleErrorDeg = 0.1, kMaxModelError = 0.03;

struct RenderCheckArgs {
  std::string session;
  render_check::RenderCheckOptions options;
  std::string blender = "blender", script, paths = "gltf,ies", out;
  bool no_truth = false;
};

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (std::size_t at; (at = s.find(',', from)) != std::string::npos; from = at + 1) out.push_back(s.substr(from, at - from));
  out.push_back(s.substr(from));
  return out;
}

int Run(RenderCheckArgs args) {
  args.options.blender = args.blender;
  args.options.script = args.script;
  args.options.paths = Split(args.paths);
  args.options.truth = !args.no_truth;
  args.options.out_dir = args.out;
  const render_check::RenderCheckJob job = render_check::PrepareRenderCheck(args.session, args.options);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = Spawn(job.blender, render_check::BlenderArgs(job), job.log_file);
  int code = 0;
  if (!WaitFor(pid, job.options.timeout_s * 1000, &code)) {
    ::kill(pid, SIGKILL);
    WaitFor(pid, 5000, &code);
    std::fprintf(stderr, "lightcap: render-check: Blender did not finish within %d s (--timeout; its log: %s)\n",
                 job.options.timeout_s, job.log_file.c_str());
    return 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (code != 0 || !std::filesystem::exists(job.result_file)) {
    std::fprintf(stderr, "lightcap: render-check: Blender failed (exit %d): %s (log: %s)\n", code,
                 render_check::BlenderFailureLine(job.log_file).c_str(), job.log_file.c_str());
    return 1;
  }
  const render_check::RenderCheckSummary s = render_check::AnalyseRenderCheck(job, seconds);
  std::printf("render-check: %s\n%s", s.out_dir.c_str(), render_check::RenderCheckLines(s).c_str());
  bool ok = true;
  for (const auto& l : s.lights)
    if (!l.found || l.position_error_m > kMaxPositionErrorM || l.direction_error_deg > kMaxAngleErrorDeg ||
        l.outer_cone_error_deg > kMaxAngleErrorDeg || l.inner_cone_error_deg > kMaxAngleErrorDeg) {
      std::fprintf(stderr, "render-check: light %s: not imported as exported\n", l.id.c_str());
      ok = false;
    }
  for (const auto& [name, p] : s.paths)
    if (p.vs_model.points == 0 || p.vs_model.max_abs_relative > kMaxModelError) {
      std::fprintf(stderr, "render-check: %s: the rendered floor departs from lightcap's model by %.1f %% (limit 3 %%)\n",
                   name.c_str(), 100 * p.vs_model.max_abs_relative);
      ok = false;
    }
  return ok ? 0 : 1;
}

}  // namespace

void RegisterRenderCheckCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand(
      "render-check", "render the exported lights in Blender (Cycles) against the truth and lightcap's model");
  auto args = std::make_shared<RenderCheckArgs>();
  cmd->add_option("SESSION", args->session, "session folder (with lightcap export's out/lights.gltf)")->required();
  cmd->add_option("--blender", args->blender, "Blender executable (default: blender on PATH)");
  cmd->add_option("--script", args->script, "render_check.py (default: beside lightcap)");
  cmd->add_option("--timeout", args->options.timeout_s, "seconds Blender may take (default 300)");
  cmd->add_option("--samples", args->options.samples, "Cycles samples per pixel (default 1)");
  cmd->add_option("--floor-pixels", args->options.floor_pixels, "floor view's longer side in pixels (default 200)");
  cmd->add_option("--view-width", args->options.view_width, "principal camera view width in pixels (default 480)");
  cmd->add_option("--light-radius", args->options.light_radius_m, "Blender light radius after import, m (default 0)");
  cmd->add_option("--seed", args->options.seed, "Cycles' seed (default 0)");
  cmd->add_option("--out", args->out, "output folder (default SESSION/out/render_check; emptied first)");
  cmd->add_option("--paths", args->paths, "gltf,ies (default both)");
  cmd->add_flag("--no-truth", args->no_truth, "do not render the truth lamps of a simulated session");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
