// The edge's hot path: finds the rig's coloured marker spheres in NV12 / I420 / BGR frames (docs/edge.md
// "Marker detector").
//
// One pass over the chroma plane classifies every 2 × 2 block through a chroma look-up table (ChromaClassTable:
// exact HSV class boxes, luma gate included), run-length encodes each block row and joins the runs of one class
// into 8-connected components with union-find, accumulating block moments on the fly. Near-grey blocks, most of a
// frame, are skipped 16 at a time without a look-up; the Y plane is read only at coloured blocks. Each component
// of a plausible size is then refined on a small window: boundary blocks (partly covered, their chroma a mix of
// marker and background) get a coverage weight from their chroma between the local background and the local
// marker colour, so the centroid and area are sub-pixel, not 2-pixel, quantities. Quality, σ and the rejections
// follow from the weighted moments.
//
//   std::string why;
//   std::optional<MarkerDetector> detector = MarkerDetector::Create(rig.color_classes, {}, &why);
//   std::vector<MarkerDetection> markers;
//   if (!detector->Detect(frame_view, &markers, &why)) count_and_skip(why);
//
// Not thread-safe (scratch buffers are reused, no allocation per frame once warm); one detector per thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/studio/studio.h"
#include "edge/detect/chroma_table.h"
#include "edge/detect/frame_view.h"

namespace lightcap::edge {

struct MarkerDetectorOptions {
  YuvMatrix matrix = YuvMatrix::kBt601Limited;  // how the YUV frames are encoded (BGR frames: ignored)
  // SetThresholds (wire.proto): accepted marker area (refined, pixels²) and smallest quality.
  double min_area_px = 12.0;  // a disc of ~2 px radius: smaller ones carry too few blocks for a centroid
  double max_area_px = 200000.0;
  double min_quality = 0.5;
  // At most this many components are refined per frame (the largest first); the rest count as
  // MarkerRejects::over_limit. Bounds the time of a frame full of colour.
  int max_candidates = 64;
  // True when usable, else false and *why names the field ("min_area_px: -1 is below 0").
  bool Check(std::string* why) const;
};

// One marker. Pixel convention of docs/wire.md: origin at the centre of the top-left pixel, x right, y down.
struct MarkerDetection {
  int color_class = 0;  // index into the classes given to Create
  // Area centroid of the marker's image region (the silhouette of the sphere, every pixel weighted by how much of
  // it the marker covers; not the projection of the sphere's centre, not weighted by brightness), pixels.
  double x = 0.0;
  double y = 0.0;
  double area_px = 0.0;  // the region's area, pixels²
  // Roundness and colour consistency, 0..1: axis_ratio · fill_ratio · colour_consistency (docs/edge.md).
  double quality = 0.0;
  double sigma_px = 0.0;  // standard deviation of the centroid per axis, pixels (noise propagation + model floor)
  double axis_ratio = 0.0;          // minor / major axis of the moment ellipse
  double fill_ratio = 0.0;          // area vs the area of the moment ellipse (min / max)
  double colour_consistency = 0.0;  // |Σ chroma| / Σ |chroma| over the core blocks (1 = one hue throughout)
  double major_axis_px = 0.0;       // full axes of the moment ellipse (uniform ellipse of the same moments)
  double minor_axis_px = 0.0;
};

// Components dropped in the last frame, by reason.
struct MarkerRejects {
  int too_small = 0;     // refined area < min_area_px (or a block component far below it)
  int too_large = 0;     // refined area > max_area_px
  int low_quality = 0;   // quality < min_quality (elongated, ragged or of mixed colour)
  int at_border = 0;     // touches the frame's edge: cut off, its centroid would be biased
  int over_limit = 0;    // beyond max_candidates
};

struct MarkerDetectorStats {
  int runs = 0;        // coloured runs of blocks
  int components = 0;  // connected components before the size filter
  int candidates = 0;  // components refined
  MarkerRejects rejects;
};

class MarkerDetector {
 public:
  // The centroid σ floor per axis (pixels) of a marker `diameter_px` across in a frame of `siting`: the RMS
  // centroid error measured without noise on rendered spheres (docs/edge.md "Accuracy"), linear in the diameter
  // between the measured 15 and 40 px, held outside 10–50 px; added in quadrature to the propagated noise.
  // Top-left's is its chroma's aliasing (a position error, ~3× the others), stated so that σ stays honest.
  static double ModelSigmaPx(ChromaSiting siting, double diameter_px);

  // nullopt with *why when the classes (ChromaClassTable::Build) or the options are invalid.
  [[nodiscard]] static std::optional<MarkerDetector> Create(const std::vector<MarkerColorClass>& classes,
                                                            const MarkerDetectorOptions& options, std::string* why);

  // Replaces the thresholds (Command SetThresholds); false with *why (and unchanged) when out of range.
  [[nodiscard]] bool SetThresholds(double min_area_px, double max_area_px, double min_quality, std::string* why);

  // The markers of `frame` into *out (cleared), ordered by class, then y, then x. False with *why (one line, the
  // frame named) when the view is invalid (CheckFrameView); *out is then empty. Never throws.
  [[nodiscard]] bool Detect(const FrameView& frame, std::vector<MarkerDetection>* out, std::string* why);

  const MarkerDetectorStats& last_stats() const { return stats_; }
  const MarkerDetectorOptions& options() const { return options_; }
  const ChromaClassTable& table() const { return table_; }

  // A run of same-class blocks in one block row (inclusive x range) and its union-find parent.
  struct Run {
    int32_t y, x0, x1, parent;
    int32_t cls;
  };
  // A component's block moments (block coordinates) and bounding box.
  struct Component {
    double n = 0, sx = 0, sy = 0;
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    int cls = 0;
    int root = 0;
  };

 private:
  MarkerDetector(ChromaClassTable table, const MarkerDetectorOptions& options)
      : table_(std::move(table)), options_(options) {}

  void Scan(const FrameView& yuv);
  bool Refine(const FrameView& yuv, const Component& c, int first_run, int end_run, MarkerDetection* out);
  static constexpr int kChannels = 6;

  ChromaClassTable table_;
  MarkerDetectorOptions options_;
  MarkerDetectorStats stats_;
  // Scratch, reused across frames.
  std::vector<Run> runs_;
  std::vector<int> run_order_;
  std::vector<Component> components_;
  std::vector<uint8_t> nv12_;     // the BGR path's conversion
  std::vector<float> window_;     // refinement: per block kChannels colour differences, kind
  std::vector<double> scratch_;
  std::vector<double> ref_;       // refinement: per ring block, the boundary weights' sensitivity to it
  std::vector<int> near_;         // refinement: the ring blocks of one boundary block's local background
};

}  // namespace lightcap::edge
