// The probe images lightcap reads from a session (docs/lights.md "Blob detection", docs/capture.md): a linear HDR
// image (.exr, .hdr) and the LDR exposures of a bracket. OpenCV's imgcodecs decodes them; these readers check what
// comes out and turn every problem into one line naming the file.
#pragma once

#include <filesystem>
#include <opencv2/core/mat.hpp>

namespace lightcap::probe {

// A linear HDR image as CV_32FC3 (B G R). InputError "PATH: ..." when it is missing, has no decoder in this
// OpenCV, does not decode or is not 32-bit float RGB.
cv::Mat ReadProbeImage(const std::filesystem::path& path);

// One LDR exposure of a bracket as stored: CV_8UC3 or CV_16UC3 (B G R). InputError as ReadProbeImage.
cv::Mat ReadBracketImage(const std::filesystem::path& path);

}  // namespace lightcap::probe
