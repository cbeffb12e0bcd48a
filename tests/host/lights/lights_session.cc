// Test support of host/lights: simulated sessions and their registered probe poses.
#include "tests/host/lights/lights_session.h"

#include <unistd.h>

#include "common/session/session_folder.h"
#include "host/register/probe_registration.h"
#include "host/register/rig_registration.h"
#include "sim/session_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap::lights::testing {

LightsSession MakeLightsSession(const std::string& scenario_file, uint64_t seed, const std::string& name,
                                const std::function<void(sim::Scenario*)>& edit) {
  sim::Scenario scenario = sim::LoadScenario(lightcap::testing::SourceDir() / "sim" / "scenarios" / scenario_file);
  scenario.seed = seed;
  if (edit) edit(&scenario);
  LightsSession s;
  s.dir = std::filesystem::temp_directory_path() / ("lightcap-lights-" + name + "-" + std::to_string(::getpid()));
  sim::SimulationOptions options;
  options.replace_existing = true;
  options.level = session::SimulationLevel::kFeatures;
  sim::WriteSession(scenario, options, s.dir);
  const session::SessionPaths paths(s.dir);
  s.truth = session::ReadTruth(paths.TruthYaml());
  s.studio = session::ReadSessionStudio(paths);
  s.probe_camera = s.studio.CamerasWithRole(CameraRole::kProbe).front()->intrinsics;
  s.blobs = session::ReadProbeBlobs(paths.BlobsYaml());
  s.truth_views = ProbeViewsFromTruth(s.truth).views;
  return s;
}

ProbeViewList RegisteredViews(const LightsSession& s, int* failed) {
  const session::SessionPaths paths(s.dir);
  std::vector<reg::WitnessCamera> cams;
  for (const StudioCamera* sc : s.studio.CamerasWithRole(CameraRole::kWitness)) {
    const session::TruthCamera* t = s.truth.FindCamera(sc->id);
    reg::WitnessCamera w;
    w.id = sc->id;
    w.unit_id = sc->unit_id;
    w.intrinsics = t->intrinsics;
    w.T_world_cam = *t->T_world_cam;
    cams.push_back(w);
  }
  reg::RigCamPrior rig_cam;
  rig_cam.T_rig_cam = s.truth.T_rig_cam;
  rig_cam.source = "studio";
  const reg::MarkerLog log(paths, cams);
  const reg::ProbeRegistration run =
      reg::RegisterProbes(*s.studio.rig, cams, log, session::ReadProbeCaptures(paths.CapturesYaml()), rig_cam, {});
  reg::WriteRegistrationOutputs(run, *s.studio.rig, cams, rig_cam, "truth", paths.OutDir());
  *failed = run.num_failed;
  return ReadProbePosesFile(paths.OutDir() / reg::kProbePosesFile);
}

const std::string& BlobLamp(const session::Truth& truth, int probe_index, int blob_index) {
  static const std::string kNone;
  for (const session::TruthProbe& p : truth.probes)
    if (p.index == probe_index)
      return blob_index < static_cast<int>(p.blob_lamps.size()) ? p.blob_lamps[blob_index] : kNone;
  return kNone;
}

}  // namespace lightcap::lights::testing
