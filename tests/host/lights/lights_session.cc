// Test support of host/lights: simulated sessions and their registered probe poses.
#include "tests/host/lights/lights_session.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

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

ProbeViewList RegisteredViews(const LightsSession& s, int* failed, bool nominal_rig_cam,
                              const Eigen::Matrix<double, 6, 6>& rig_cam_covariance) {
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
  rig_cam.T_rig_cam = nominal_rig_cam ? *s.studio.rig->T_rig_cam : s.truth.T_rig_cam;
  rig_cam.source = "studio";
  rig_cam.covariance = rig_cam_covariance;
  const reg::MarkerLog log(paths, cams);
  const reg::ProbeRegistration run =
      reg::RegisterProbes(*s.studio.rig, cams, log, session::ReadProbeCaptures(paths.CapturesYaml()), rig_cam, {});
  reg::WriteRegistrationOutputs(run, *s.studio.rig, cams, rig_cam, "truth", paths.OutDir());
  *failed = run.num_failed;
  return ReadProbePosesFile(paths.OutDir() / reg::kProbePosesFile);
}

void ExpectLightsMatchTruth(const std::filesystem::path& lights_json, const session::Truth& truth) {
  std::ifstream in(lights_json);
  ASSERT_TRUE(in.good()) << lights_json;
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["lights"].size(), truth.lamps.size());
  const auto vec3 = [](const nlohmann::json& a) {
    return Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  };
  constexpr double kDeg = 180.0 / std::numbers::pi;
  for (const session::TruthLamp& lamp : truth.lamps) {
    const nlohmann::json* best = nullptr;
    double best_d = 1e9;
    for (const nlohmann::json& l : j["lights"]) {
      const double d = (vec3(l["position_m"]) - lamp.position_m).norm();
      if (d < best_d) {
        best_d = d;
        best = &l;
      }
    }
    ASSERT_NE(best, nullptr);
    const nlohmann::json& l = *best;
    ASSERT_EQ(l["status"], "ok") << lamp.id;
    const Eigen::Vector3d d = vec3(l["direction"]);
    const double dir_err_deg = std::atan2(d.cross(lamp.direction).norm(), d.dot(lamp.direction)) * kDeg;
    const double beam_err_deg = l["beam_angle_deg"].get<double>() - lamp.BeamAngleRad() * kDeg;
    const double k2_err = l["k2"].get<double>() - lamp.k2;
    const double position_sigma = vec3(l["position_sigma_m"]).norm();
    std::printf(
        "%-7s position %.2f mm (sigma %.2f), direction %.3f deg (sigma %.3f), k2 %+.3f %% (sigma %.3f %%), "
        "beam %+.3f deg (sigma %.3f)\n",
        lamp.id.c_str(), 1e3 * best_d, 1e3 * position_sigma, dir_err_deg, l["direction_sigma_deg"].get<double>(),
        100 * k2_err / lamp.k2, 100 * l["k2_sigma"].get<double>() / lamp.k2, beam_err_deg,
        l["beam_angle_sigma_deg"].get<double>());
    EXPECT_LT(best_d, 0.01) << lamp.id;
    EXPECT_LT(best_d, 4 * position_sigma) << lamp.id;
    EXPECT_LT(dir_err_deg, 0.5) << lamp.id;
    EXPECT_LT(dir_err_deg, 4 * l["direction_sigma_deg"].get<double>()) << lamp.id;
    EXPECT_LT(std::abs(beam_err_deg), 0.5) << lamp.id;
    EXPECT_LT(std::abs(beam_err_deg), 4 * l["beam_angle_sigma_deg"].get<double>()) << lamp.id;
    EXPECT_LT(std::abs(k2_err / lamp.k2), 0.02) << lamp.id;
    EXPECT_LT(std::abs(k2_err), 4 * l["k2_sigma"].get<double>()) << lamp.id;
  }
}

const std::string& BlobLamp(const session::Truth& truth, int probe_index, int blob_index) {
  static const std::string kNone;
  for (const session::TruthProbe& p : truth.probes)
    if (p.index == probe_index)
      return blob_index < static_cast<int>(p.blob_lamps.size()) ? p.blob_lamps[blob_index] : kNone;
  return kNone;
}

}  // namespace lightcap::lights::testing
