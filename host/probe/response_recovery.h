// Recovering the probe camera's inverse response from its own exposure brackets: Debevec & Malik (SIGGRAPH 1997)
// through OpenCV's photo module (cv::CalibrateDebevec), into the table the HDR merge uses (host/probe/hdr_merge.h,
// probes/response.yaml with source "recovered"; docs/capture.md "The camera response").
//
// Method: `samples` samples are picked from the brackets and passed to cv::CalibrateDebevec as one strip image per
// exposure (so OpenCV's grid sampling takes exactly those pixels). A sample is a pixel over a window of W = min(5,
// exposures) consecutive exposures (in time order) in which it is neither black nor clipped in any channel:
// OpenCV weights clipped and black values (hat weight 1 at the ends), and a clipped value is only a lower bound
// that, fitted, bends the top of the curve up by stops. For a geometric bracket (equal ratios within 0.2 %) a
// window may start at any exposure (its offset ln(t_s/t_0) folds into the sample's free ln E); otherwise all start
// at the start with the most candidates. Candidates (a grid of ≈ 20000 pixels a capture) are binned by the green
// DN of their window's longest exposure, 32 bins, and picked evenly in raster order, the same number from every
// bin that has them (water-filling), so the curve is sampled over its whole range. Debevec solves, per channel, for
// g(z) = ln x(z) + const from g(z_ij) = ln E_i + ln t_j with a hat weight and a second-difference smoothness term λ.
// Its curve is known up to scale: each channel's g is taken relative to its value at mid-grey (z = 128) and the three
// are averaged (the tone curve is one curve; white balance only scales a channel). The table is then made
// non-decreasing outward from mid-grey, its clip entry (z = 255, never sampled, so only the smoothness term sets it) is
// put half a step above z = 254 — the smallest x that clips, like the simulator's — and the whole table is scaled so
// that entry is 1; exposure_of_dn[0] = 0. gain = 1: the merged radiance is then in units of "x = 1 in one second", an
// unknown scale per body, which only matters against a photometric reference (lightcap estimate --lux).
//
// Only 8-bit brackets (OpenCV's Debevec is 8-bit); 16-bit or RAW output is linear: use source linear_raw.
#pragma once

#include <string>
#include <vector>

#include "host/probe/hdr_merge.h"

namespace lightcap::probe {

struct ResponseRecoveryOptions {
  int samples = 150;   // samples, 50 … 2000; Debevec needs samples·(W − 1) > 255; the solve is dense
  double lambda = 10;  // smoothness weight (OpenCV's default)

  // True when usable; otherwise *why names the field.
  bool Check(std::string* why) const;
};

struct RecoveredResponse {
  ResponseTable table;     // max_dn 255, gain 1, exposure_of_dn[255] = 1
  int samples_used = 0;    // pixels actually sampled (fewer than asked when the brackets have fewer distinct ones)
  int exposures = 0;       // per capture
  int window = 0;          // exposures per sample (W above)
  bool geometric = false;  // the bracket has equal ratios: windows start anywhere
  int captures = 0;
  // The largest |g_c(z) − ḡ(z)| over the channels and z ∈ [16, 239], in stops: how much the channels' curves
  // disagree (noise, or a per-channel tone curve that one table cannot hold).
  double channel_spread_stops = 0;
};

// `captures`: one bracket set each, all with the same exposure times in the same order, CV_8UC3 images of one
// size within a capture. Throws std::invalid_argument naming the problem (no capture, fewer than 2 distinct
// times, times that differ between captures, a non-8-bit image, a bad option, a non-finite curve).
RecoveredResponse RecoverResponseDebevec(const std::vector<std::vector<Exposure>>& captures,
                                         const ResponseRecoveryOptions& options = {});

}  // namespace lightcap::probe
