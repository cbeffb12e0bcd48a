// Matching on the large scenario (50 lamps, 200 probes, features level, true poses): every lamp seen by ≥ 2 probes
// is one light, no false lights, no blob on a wrong lamp, and every blob of a triangulable lamp is matched.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "host/lights/blob_matching.h"
#include "host/lights/light_estimator.h"
#include "host/lights/synthetic_lights.h"
#include "tests/host/lights/lights_session.h"

namespace lightcap::lights {
namespace {

// The large session once per process (seconds to write).
const testing::LightsSession& LargeSession() {
  static const testing::ScopedLightsSession s(testing::MakeLightsSession("large.yaml", 1, "large"));
  return s.session;
}

// The truth lamp each estimated light's blobs come from: all of a light's blobs must name one lamp, that lamp must
// be the nearest truth lamp to the estimate, and no two lights may share a lamp.
void ExpectCorrectMatching(const session::Truth& truth, const LightEstimates& e) {
  std::map<std::string, int> seen_by;
  for (const session::TruthProbe& p : truth.probes)
    for (const std::string& id : std::set<std::string>(p.blob_lamps.begin(), p.blob_lamps.end())) ++seen_by[id];
  std::set<std::string> claimed;
  for (const LightEstimate& l : e.lights) {
    std::set<std::string> lamps;
    for (const LightObservation& o : l.observations)
      lamps.insert(testing::BlobLamp(truth, o.probe_index, o.blob_index));
    ASSERT_EQ(lamps.size(), 1u) << "light " << l.id << " mixes the blobs of " << lamps.size() << " lamps";
    const std::string& lamp = *lamps.begin();
    EXPECT_TRUE(claimed.insert(lamp).second) << "lamp " << lamp << " is two lights";
    const session::TruthLamp* nearest = nullptr;
    for (const session::TruthLamp& t : truth.lamps)
      if (nearest == nullptr || (t.position_m - l.triangulation.position_m).norm() <
                                    (nearest->position_m - l.triangulation.position_m).norm())
        nearest = &t;
    EXPECT_EQ(nearest->id, lamp) << "light " << l.id;
    // Every blob of the lamp is in the light (none left over as a single-probe light or lost).
    EXPECT_EQ(static_cast<int>(l.observations.size()), seen_by[lamp]) << "lamp " << lamp;
  }
  int triangulable = 0;
  for (const auto& [id, n] : seen_by) triangulable += n >= 2 ? 1 : 0;
  EXPECT_EQ(static_cast<int>(e.lights.size()), triangulable);
  int single = 0;
  for (const auto& [id, n] : seen_by) single += n == 1 ? 1 : 0;
  EXPECT_EQ(static_cast<int>(e.single_probe_lights.size()), single);
}

TEST(LightsMatching, LargeScenarioEveryLampMatchedNoFalseLights) {
  const testing::LightsSession& s = LargeSession();
  ASSERT_EQ(s.truth.lamps.size(), 50u);
  ASSERT_EQ(s.truth.probes.size(), 200u);
  const LightEstimates e = EstimateLights(s.probe_camera, s.truth_views, s.blobs, s.studio.radiometric_alpha, {});
  EXPECT_EQ(e.lights.size(), 50u);
  ExpectCorrectMatching(s.truth, e);
  EXPECT_EQ(e.num_matched_blobs, e.num_blobs);
}

// The synthetic scene at the same scale with pose noise (0.05°, 0.5 mm per axis, about the registration's σ):
// matching must still be exact with the gate widened by the pose covariance.
TEST(LightsMatching, SyntheticFiftyLampsWithPoseNoise) {
  SyntheticSceneOptions o;
  o.num_lamps = 50;
  o.num_probes = 200;
  o.area_min_m = {-5, -4};
  o.area_max_m = {5, 4};
  o.pose_rotation_sigma_rad = 0.05 * M_PI / 180.0;
  o.pose_translation_sigma_m = 0.5e-3;
  const SyntheticLightScene s = MakeSyntheticLightScene(o);
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
  std::map<int, int> seen_by;
  for (const auto& lamps : s.blob_lamp)
    for (int j : lamps) ++seen_by[j];
  int triangulable = 0;
  for (const auto& [j, n] : seen_by) triangulable += n >= 2 ? 1 : 0;
  EXPECT_EQ(static_cast<int>(e.lights.size()), triangulable);
  std::set<int> claimed;
  for (const LightEstimate& l : e.lights) {
    std::set<int> lamps;
    for (const LightObservation& o2 : l.observations) lamps.insert(s.blob_lamp[o2.probe_index][o2.blob_index]);
    ASSERT_EQ(lamps.size(), 1u) << l.id;
    EXPECT_TRUE(claimed.insert(*lamps.begin()).second);
    EXPECT_EQ(static_cast<int>(l.observations.size()), seen_by[*lamps.begin()]) << l.id;
  }
}

}  // namespace
}  // namespace lightcap::lights
