// Tests of probes/captures.yaml and blobs.yaml: exact round trips and one-line errors.
#include "common/session/probe_files.h"

#include <gtest/gtest.h>

#include "common/base/error.h"
#include "tests/testing/test_support.h"

namespace lightcap::session {
namespace {

using testing::ErrorOf;

TEST(ProbeCaptures, RoundTripsExactly) {
  ProbeCaptures c;
  c.camera_id = "probe";
  c.captures.push_back({0, 1700000000123456789, "probes/probe_0000.hdr", {}});
  c.captures.push_back({1, 1700000002123456789, "", {{"probes/probe_0001_b0.png", 1.0 / 3000}, {"b1.png", 0.1}}});
  const std::string text = ProbeCapturesToYaml(c);
  const ProbeCaptures back = ParseProbeCaptures(text, "captures.yaml");
  ASSERT_EQ(back.captures.size(), 2u);
  EXPECT_EQ(back.camera_id, "probe");
  EXPECT_EQ(back.captures[0].capture_timestamp_ns, 1700000000123456789);
  EXPECT_EQ(back.captures[0].hdr_file, "probes/probe_0000.hdr");
  ASSERT_EQ(back.captures[1].brackets.size(), 2u);
  EXPECT_EQ(back.captures[1].brackets[0].exposure_time_s, 1.0 / 3000);  // 17 digits: bit-identical
  EXPECT_EQ(ProbeCapturesToYaml(back), text);
}

TEST(ProbeCaptures, IndicesMustBeInOrder) {
  EXPECT_EQ(ErrorOf([] {
              ParseProbeCaptures(
                  "format: lightcap.captures/1\ncamera_id: p\ncaptures:\n"
                  "  - {probe_index: 1, capture_timestamp_ns: 5}\n",
                  "c.yaml");
            }),
            "c.yaml:4: captures[0].probe_index: expected probe index 0 (entries in index order from 0), got 1");
}

TEST(ProbeBlobs, RoundTripsExactly) {
  ProbeBlobs b;
  b.camera_id = "probe";
  b.probes.push_back({0, {{{1234.5678901234567, 0.1}, 1e-3 / 7, 123.25, false}, {{1, 2}, 0.0, 1.0, true}}});
  b.probes.push_back({1, {}});
  const std::string text = ProbeBlobsToYaml(b);
  const ProbeBlobs back = ParseProbeBlobs(text, "blobs.yaml");
  ASSERT_EQ(back.probes.size(), 2u);
  ASSERT_EQ(back.probes[0].blobs.size(), 2u);
  EXPECT_EQ(back.probes[0].blobs[0].centroid_px, b.probes[0].blobs[0].centroid_px);
  EXPECT_EQ(back.probes[0].blobs[0].brightness_sum, b.probes[0].blobs[0].brightness_sum);
  EXPECT_TRUE(back.probes[0].blobs[1].saturated);
  EXPECT_TRUE(back.probes[1].blobs.empty());
  EXPECT_EQ(ProbeBlobsToYaml(back), text);
}

TEST(ProbeBlobs, ErrorsNameTheField) {
  const std::string head = "format: lightcap.blobs/1\ncamera_id: p\nprobes:\n  - probe_index: 0\n    blobs:\n";
  EXPECT_EQ(ErrorOf([&] {
              ParseProbeBlobs(head + "      - {x: 1, y: 2, brightness_sum: 3, area_px: 0, saturated: false}\n",
                              "b.yaml");
            }),
            "b.yaml:6: probes[0].blobs[0].area_px: must be > 0, got 0");
  EXPECT_EQ(ErrorOf([&] {
              ParseProbeBlobs(head + "      - {x: 1, y: 2, brightness: 3, area_px: 1, saturated: false}\n", "b.yaml");
            }),
            "b.yaml:6: probes[0].blobs[0].brightness: unknown field 'brightness' (known: x, y, brightness_sum, "
            "area_px, saturated)");
}

TEST(ProbeBlobs, SortsInRasterOrder) {
  std::vector<ProbeBlob> blobs = {{{5, 2}, 1, 1, false}, {{1, 3}, 1, 1, false}, {{2, 2}, 1, 1, false}};
  SortBlobsRaster(&blobs);
  EXPECT_EQ(blobs[0].centroid_px, Eigen::Vector2d(2, 2));
  EXPECT_EQ(blobs[1].centroid_px, Eigen::Vector2d(5, 2));
  EXPECT_EQ(blobs[2].centroid_px, Eigen::Vector2d(1, 3));
}

}  // namespace
}  // namespace lightcap::session
