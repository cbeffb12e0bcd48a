// Reading probe images through OpenCV's imgcodecs with one-line errors (host/probe/probe_image.h).
#include "host/probe/probe_image.h"

#include <opencv2/imgcodecs.hpp>

#include <string>

#include "common/base/error.h"

namespace lightcap::probe {
namespace {

// imread with its problems as InputErrors: a file that is missing, has no decoder, throws or decodes to nothing.
cv::Mat Decode(const std::filesystem::path& path, int flags) {
  const std::string name = path.string();
  if (!std::filesystem::exists(path)) throw InputError(name + ": no such file");
  if (!cv::haveImageReader(name)) {
    throw InputError(
        name + ": this OpenCV cannot read " + path.extension().string() +
        (path.extension() == ".exr" ? " (built without OpenEXR, or OPENCV_IO_ENABLE_OPENEXR=0: use .hdr)" : " files"));
  }
  cv::Mat image;
  try {
    image = cv::imread(name, flags);
  } catch (const cv::Exception& e) {
    throw InputError(name + ": unreadable image (" + e.err + ")");
  }
  if (image.empty()) throw InputError(name + ": unreadable image");
  return image;
}

}  // namespace

cv::Mat ReadProbeImage(const std::filesystem::path& path) {
  cv::Mat image = Decode(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
  if (image.type() != CV_32FC3)
    throw InputError(path.string() + ": not a linear HDR image (32-bit float RGB; .hdr or .exr), OpenCV type " +
                     std::to_string(image.type()));
  return image;
}

cv::Mat ReadBracketImage(const std::filesystem::path& path) {
  cv::Mat image = Decode(path, cv::IMREAD_UNCHANGED);
  if (image.type() != CV_8UC3 && image.type() != CV_16UC3)
    throw InputError(path.string() + ": not an 8- or 16-bit RGB exposure (OpenCV type " +
                     std::to_string(image.type()) + ")");
  return image;
}

}  // namespace lightcap::probe
