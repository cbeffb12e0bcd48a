// The simulator's frame sources for the edge (sim/edge_sources/edge_sources.h): sim::RegisterEdgeSources() puts
// kind synthetic into the edge's registry, and OpenFrameSource then opens both of its levels on the default
// scenario. What the sources hand out is tested through lightcap-edge processes (tests/edge/edge_daemon_test.cc,
// tests/edge/synthetic_features_test.cc); here, the registration and the dispatch by level.
#include "sim/edge_sources/edge_sources.h"

#include <gtest/gtest.h>

#include "edge/source/source_registry.h"
#include "tests/testing/test_support.h"

namespace lightcap::sim {
namespace {

using edge::Frame;
using edge::FrameSource;
using edge::SourceConfig;
using edge::SourceKind;
using edge::SourceLevel;
using edge::SourceStatus;

std::unique_ptr<FrameSource> OtherFactory(const SourceConfig&, std::string* why) {
  *why = "not the simulator's";
  return nullptr;
}

SourceConfig SyntheticConfig(SourceLevel level, const std::string& camera) {
  SourceConfig config;
  config.kind = SourceKind::kSynthetic;
  config.level = level;
  config.scenario = (lightcap::testing::SourceDir() / "sim/scenarios/default.yaml").string();
  config.camera = camera;
  config.fps = 0.0;
  config.frame_limit = 2;
  return config;
}

class SimEdgeSources : public ::testing::Test {
 protected:
  void SetUp() override { RegisterEdgeSources(); }
};

TEST_F(SimEdgeSources, RegistrationAddsSyntheticOnceAndKeepsItsFactory) {
  EXPECT_TRUE(edge::HasSourceKind(SourceKind::kSynthetic));
  EXPECT_EQ(edge::RegisteredFrameSource(SourceKind::kSynthetic), &OpenSyntheticSource);
  EXPECT_EQ(edge::AvailableSourceKinds(),
            (std::vector<std::string>{"libcamera", "v4l2", "files", "pattern", "synthetic"}));
  RegisterEdgeSources();  // idempotent
  EXPECT_EQ(edge::AvailableSourceKinds().size(), 5u);
  std::string why;
  EXPECT_FALSE(edge::RegisterFrameSource(SourceKind::kSynthetic, &OtherFactory, &why));
  EXPECT_EQ(why, "source kind 'synthetic' is already registered with another factory");
  EXPECT_EQ(edge::RegisteredFrameSource(SourceKind::kSynthetic), &OpenSyntheticSource);
}

TEST_F(SimEdgeSources, LevelImagesRendersTheScenarioCamerasFrames) {
  SourceConfig config = SyntheticConfig(SourceLevel::kImages, "w0");
  config.start_frame = 30;
  std::string why;
  std::unique_ptr<FrameSource> source = edge::OpenFrameSource(config, &why);
  ASSERT_NE(source, nullptr) << why;
  ASSERT_TRUE(source->Start(&why)) << why;
  EXPECT_EQ(source->info().kind, "synthetic");
  Frame frame;
  for (uint64_t i = 0; i < 2; ++i) {
    ASSERT_EQ(source->Next(&frame, 10000, &why), SourceStatus::kFrame) << why;
    EXPECT_EQ(frame.frame_index, 30 + i);
    EXPECT_EQ(frame.width, 1920);
    EXPECT_EQ(frame.height, 1080);
    EXPECT_FALSE(frame.features.has_value());
    EXPECT_FALSE(frame.storage.empty());
  }
  EXPECT_EQ(source->Next(&frame, 10000, &why), SourceStatus::kEnd);
  source->Stop();
}

TEST_F(SimEdgeSources, LevelFeaturesHandsOutTheSimulatorsFeatureFrames) {
  SourceConfig config = SyntheticConfig(SourceLevel::kFeatures, "w0");
  config.speed = 10000.0;  // the largest edge.yaml allows: two frames of the scenario are due at once
  std::string why;
  std::unique_ptr<FrameSource> source = edge::OpenFrameSource(config, &why);
  ASSERT_NE(source, nullptr) << why;
  ASSERT_TRUE(source->Start(&why)) << why;
  Frame frame;
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(source->Next(&frame, 10000, &why), SourceStatus::kFrame) << why;
    ASSERT_TRUE(frame.features.has_value());
    EXPECT_EQ(frame.features->frame_index(), frame.frame_index);
    EXPECT_TRUE(frame.storage.empty());
  }
  EXPECT_EQ(source->Next(&frame, 10000, &why), SourceStatus::kEnd);
  source->Stop();
}

TEST_F(SimEdgeSources, AnUnknownCameraIsRefusedWithOneLineNamingTheScenariosCameras) {
  for (SourceLevel level : {SourceLevel::kImages, SourceLevel::kFeatures}) {
    const SourceConfig config = SyntheticConfig(level, "w99");
    std::string why;
    EXPECT_EQ(edge::OpenFrameSource(config, &why), nullptr);
    EXPECT_EQ(why.rfind("synthetic source: scenario " + config.scenario + " has no witness ", 0), 0u) << why;
    EXPECT_NE(why.find("camera 'w99'"), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace lightcap::sim
