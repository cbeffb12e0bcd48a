// Linear HDR image files: OpenEXR (lossless float, the session's probe format) and Radiance .hdr (RGBE).
#pragma once

#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <string>

namespace lightcap::sim {

// Writes a CV_32FC3 linear image (channels B, G, R as OpenCV holds them) through OpenCV's imgcodecs; the format
// follows the extension:
//   .exr  OpenEXR, 32-bit float per channel, ZIP compression: lossless, keeps negative values. The session's
//         probe format: blob sums survive write + read bit-exactly. (Debian's OpenCV 4.6 has the OpenEXR codec
//         enabled; cv::haveImageWriter(".exr") says so at run time.)
//   .hdr  Radiance RGBE: an 8-bit mantissa per channel with one shared exponent, i.e. a quantisation step of
//         1/m of the pixel's brightest channel (m ∈ [128, 256) its mantissa: 0.39–0.78 %), coarser still
//         relative to darker channels. OpenCV's codec truncates on write and adds no half step on read (a bias
//         of −0.5 step); this writer first dithers each channel by a deterministic uniform fraction of a step
//         (hashed from the pixel position), which makes the stored value an unbiased stochastic rounding:
//         per pixel |error| < 1 step, mean 0, independent between pixels. A blob sum over N pixels is then off
//         by ~step/√(6N) — ~0.02 % for a 200-pixel blob, where rounding to nearest would leave the same error
//         in every pixel of a flat (noise-free) blob, up to 0.39 % of the sum (0.7 % in a dark channel).
//         Negatives become 0.
// Returns false and sets *why (when not null) for another extension, another type, or a failed write.
[[nodiscard]] bool WriteRadianceHdr(const std::filesystem::path& path, const cv::Mat& image, std::string* why = nullptr);

// Reads an .exr or .hdr file as CV_32FC3 (B, G, R, linear). Returns an empty Mat and sets *why (when not null)
// when the file is missing, unreadable or not 3-channel.
cv::Mat ReadRadianceHdr(const std::filesystem::path& path, std::string* why = nullptr);

}  // namespace lightcap::sim
