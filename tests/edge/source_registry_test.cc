// The edge's frame-source registry (edge/source/source_registry.h) in a process that registers nothing, as in the
// edge-only/aarch64 build: the built-in kinds open, synthetic is refused with one line naming source.kind and the
// kinds this build has, and nothing can take over a built-in kind. Registering the simulator's synthetic source
// is tested where it lives (tests/sim/edge_sources_test.cc).
#include "edge/source/source_registry.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace lightcap::edge {
namespace {

std::unique_ptr<FrameSource> RefusingFactory(const SourceConfig&, std::string* why) {
  *why = "this factory is never registered";
  return nullptr;
}

TEST(SourceRegistry, AnUnregisteredKindIsRefusedWithOneLineNamingTheFieldAndTheKindsOfThisBuild) {
  EXPECT_FALSE(HasSourceKind(SourceKind::kSynthetic));
  EXPECT_EQ(RegisteredFrameSource(SourceKind::kSynthetic), nullptr);
  EXPECT_EQ(AvailableSourceKinds(), (std::vector<std::string>{"libcamera", "v4l2", "files", "pattern"}));
  SourceConfig config;
  config.kind = SourceKind::kSynthetic;
  config.scenario = "scenario.yaml";
  config.camera = "w0";
  std::string why;
  EXPECT_EQ(OpenFrameSource(config, &why), nullptr);
  EXPECT_EQ(why.rfind("source.kind: 'synthetic' is not in this build (this build has: libcamera, v4l2, files, "
                      "pattern); 'synthetic' is the simulator's",
                      0),
            0u)
      << why;
  EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  EXPECT_EQ(why, UnavailableSourceKindMessage(SourceKind::kSynthetic));
}

TEST(SourceRegistry, BuiltInKindsCannotBeRegisteredAndANullFactoryIsRefused) {
  for (SourceKind kind : {SourceKind::kLibcamera, SourceKind::kV4l2, SourceKind::kFiles, SourceKind::kPattern}) {
    std::string why;
    EXPECT_FALSE(RegisterFrameSource(kind, &RefusingFactory, &why)) << SourceKindName(kind);
    EXPECT_EQ(
        why, std::string("source kind '") + SourceKindName(kind) + "' is built into the edge and cannot be registered");
    EXPECT_TRUE(HasSourceKind(kind));
    EXPECT_EQ(RegisteredFrameSource(kind), nullptr);
  }
  std::string why;
  EXPECT_FALSE(RegisterFrameSource(SourceKind::kSynthetic, nullptr, &why));
  EXPECT_EQ(why, "source kind 'synthetic': no factory given");
  EXPECT_FALSE(HasSourceKind(SourceKind::kSynthetic));
}

TEST(SourceRegistry, ABuiltInKindOpensWithoutRegistration) {
  SourceConfig config;
  config.kind = SourceKind::kPattern;
  config.width = 64;
  config.height = 48;
  config.fps = 0.0;
  config.frame_limit = 2;
  std::string why;
  std::unique_ptr<FrameSource> source = OpenFrameSource(config, &why);
  ASSERT_NE(source, nullptr) << why;
  ASSERT_TRUE(source->Start(&why)) << why;
  Frame frame;
  ASSERT_EQ(source->Next(&frame, 1000, &why), SourceStatus::kFrame) << why;
  EXPECT_EQ(frame.width, 64);
  EXPECT_EQ(frame.height, 48);
  EXPECT_EQ(source->info().kind, "pattern");
  source->Stop();
}

}  // namespace
}  // namespace lightcap::edge
