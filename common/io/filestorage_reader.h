// Reading OpenCV FileStorage files (YAML, JSON, XML) safely: what OpenCV 4.6's parsers crash, hang or allocate
// without bound on is refused first (common/io/filestorage_shape.h, docs/fuzzing.md), and every failure is an
// InputError of one line naming the file (and the node).
//
//   const cv::FileStorage fs = OpenFileStorageForReading(path);
//   const cv::Mat k = ReadFileStorageMatrix(fs["camera_matrix"], path.string(), "camera_matrix");
#pragma once

#include <opencv2/core/persistence.hpp>

#include <filesystem>
#include <string>

namespace lightcap {

// The file's text checked for shape, then parsed by OpenCV from memory. InputError with the file (and the line of
// a syntax error) otherwise.
cv::FileStorage OpenFileStorageForReading(const std::filesystem::path& path);

// An opencv-matrix of any numeric type with one channel, as CV_64F with finite entries. Its rows × cols are checked
// against its data before OpenCV allocates (a damaged size must not allocate gigabytes). InputError naming `file`
// and `field` otherwise.
cv::Mat ReadFileStorageMatrix(const cv::FileNode& node, const std::string& file, const std::string& field);

}  // namespace lightcap
