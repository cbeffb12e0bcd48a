// lightcap export: the estimated lights as glTF, USD, IES and JSON for artists' tools (docs/exports.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"
#include "host/export/export_scene.h"
#include "host/export/gltf_writer.h"
#include "host/export/ies_writer.h"
#include "host/export/json_writer.h"
#include "host/export/usd_writer.h"
#include "host/lights/lights_file.h"

namespace lightcap::cli {
namespace {

struct ExportArgs {
  std::string session;
  std::string formats = "gltf,usd,ies,json";
  std::string lights;  // default SESSION/out/lights.json
  std::string out;     // default SESSION/out
};

std::set<std::string> ParseFormats(const std::string& list) {
  static const std::set<std::string> kKnown{"gltf", "usd", "ies", "json"};
  std::set<std::string> formats;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    if (!kKnown.count(name))
      throw InputError("--format: '" + name + "' is not one of gltf, usd, ies, json");
    formats.insert(name);
  }
  if (formats.empty()) throw InputError("--format: empty list (use gltf, usd, ies, json)");
  return formats;
}

int Run(const ExportArgs& args) {
  const std::set<std::string> formats = ParseFormats(args.formats);
  const session::SessionPaths paths(args.session);
  const std::filesystem::path lights_path =
      args.lights.empty() ? paths.OutDir() / lights::kLightsFile : std::filesystem::path(args.lights);
  const exporter::ExportScene scene = exporter::ReadExportScene(args.session, lights_path);
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "lightcap export: warning: %s\n", w.c_str());
  const std::filesystem::path out = args.out.empty() ? paths.OutDir() : std::filesystem::path(args.out);
  std::filesystem::create_directories(out);
  std::string written;
  const auto note = [&written](const std::string& name) { written += (written.empty() ? "" : ", ") + name; };
  // USD references the IES files: they are written with it.
  if (formats.count("ies") || formats.count("usd")) {
    std::filesystem::create_directories(out / "ies");
    exporter::WriteIesFiles(scene, out / "ies");
    note("ies/ (" + std::to_string(scene.lights.size()) + " files)");
  }
  if (formats.count("gltf")) {
    exporter::WriteGltf(scene, out / "lights.gltf");
    note("lights.gltf");
  }
  if (formats.count("usd")) {
    exporter::WriteUsda(scene, "ies", out / "lights.usda");
    note("lights.usda");
  }
  if (formats.count("json")) {
    exporter::WriteExportJson(scene, out / "lights_export.json");
    note("lights_export.json");
  }
  std::printf("exported %zu lights (%s), %zu cameras, %zu probes: %s in %s\n", scene.lights.size(),
              scene.photometric ? "candela" : "relative intensities", scene.cameras.size(), scene.probes.size(),
              written.c_str(), out.string().c_str());
  return scene.lights_left_out == 0 ? 0 : 1;
}

}  // namespace

void RegisterExportCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("export", "export the estimated lights as glTF, USD, IES and JSON");
  auto args = std::make_shared<ExportArgs>();
  cmd->add_option("SESSION", args->session, "session folder")->required();
  cmd->add_option("--format", args->formats, "comma-separated formats: gltf, usd, ies, json (default all)");
  cmd->add_option("--lights", args->lights, "lights file (default SESSION/out/lights.json)");
  cmd->add_option("--out", args->out, "output folder (default SESSION/out)");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
