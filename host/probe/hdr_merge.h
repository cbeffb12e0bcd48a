// Merging LDR exposure brackets into a linear radiance image with a saturation mask (issue 9; docs/capture.md
// "HDR merge").
//
// Method: per pixel and channel, every exposure k whose value z_k is neither 0 nor the clip value MaxDn gives an
// estimate L_k = x(z_k)/(gain·t_k) (x the response table's relative exposure of z_k); the merge is the
// inverse-variance mean Σ w_k·L_k / Σ w_k with w_k = (t_k/q(z_k))², q(z) the step of the table around z (the
// quantisation interval of a DN in x, so the σ of L_k is ∝ q/t_k). This favours, per pixel, the exposure that
// puts it highest on the curve short of the clip, and averages the others in by their precision. A clipped value
// has weight zero: it is a lower bound, never an estimate. Where every exposure is clipped the value is that lower
// bound from the shortest exposure (x of the clip threshold/(gain·t_min)), and the pixel is set in `saturated`;
// where every exposure is black, 0.
#pragma once

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace lightcap::probe {

// The camera's inverse response: exposure_of_dn[z] = the relative exposure x ∈ [0, 1] (x = 1: the sensor clips)
// that DN z stands for, z = 0 … max_dn; exposure_of_dn[max_dn] = the smallest x that clips (a lower bound). From
// the camera's calibration, a linear RAW (x = z/max_dn) or a recovered curve.
struct ResponseTable {
  int max_dn = 255;
  std::vector<double> exposure_of_dn;
  double gain = 1.0;  // radiance units: L = x/(gain·t)

  // True when usable (max_dn + 1 non-decreasing values in [0, 1], gain > 0); otherwise *why names the problem.
  bool Check(std::string* why) const;
};

// x = z/max_dn: a linear sensor read raw.
ResponseTable LinearResponse(int bits, double gain = 1.0);

struct Exposure {
  cv::Mat image;  // CV_8UC3 (max_dn 255) or CV_16UC3, the same size for all
  double time_s = 0.0;
};

struct HdrMerge {
  cv::Mat radiance;   // CV_32FC3, the channels in the images' order
  cv::Mat saturated;  // CV_8UC1, 255 where some channel clips in the shortest exposure (the blob detector's mask)
  int clipped_everywhere = 0;  // pixel channels clipped in every exposure (their value is a lower bound)
};

// Throws std::invalid_argument naming the problem: no exposure, sizes or types that differ, a type that does
// not fit max_dn, a non-positive time, an invalid table.
HdrMerge MergeBrackets(const std::vector<Exposure>& exposures, const ResponseTable& response);

}  // namespace lightcap::probe
