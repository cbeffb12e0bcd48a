// Safe FileStorage reading (common/io/filestorage_reader.h).
#include "common/io/filestorage_reader.h"

#include <opencv2/core.hpp>

#include <charconv>
#include <new>
#include <stdexcept>

#include "common/base/error.h"
#include "common/io/filestorage_shape.h"
#include "common/io/text_file.h"

namespace lightcap {
namespace {

// The line of an OpenCV parse error: its func holds "<name>(<line>): <problem>" (memory mode: an empty name).
int ErrorLine(const cv::Exception& e, std::string* problem) {
  const std::string& where = e.func;
  const std::size_t open = where.find('('), close = where.find("): ");
  if (open == std::string::npos || close == std::string::npos || close <= open + 1) return 0;
  int line = 0;
  const char* first = where.data() + open + 1;
  const char* last = where.data() + close;
  const auto [end, ec] = std::from_chars(first, last, line);
  if (ec != std::errc() || end != last || line <= 0) return 0;
  *problem = where.substr(close + 3);
  return line;
}

}  // namespace

cv::FileStorage OpenFileStorageForReading(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string text = ReadTextFile(path);
  CheckFileStorageXmlShape(text, file);
  CheckFileStorageYamlShape(text, file);
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    std::string problem;
    if (const int line = ErrorLine(e, &problem); line > 0)
      throw InputError({file, line, ""}, "FileStorage syntax error: " + problem);
    throw InputError({file, 0, ""},
                     "not an OpenCV FileStorage file (YAML must begin with '%YAML:1.0'; JSON with "
                     "'{'; XML with '<?xml'): " +
                         e.err);
  }
  if (!fs.isOpened()) throw InputError({file, 0, ""}, "not an OpenCV FileStorage file");
  return fs;
}

cv::Mat ReadFileStorageMatrix(const cv::FileNode& node, const std::string& file, const std::string& field) {
  const auto fail = [&](const std::string& problem) { throw InputError({file, 0, field}, problem); };
  cv::Mat m;
  try {
    if (node.isMap()) {
      // OpenCV allocates rows x cols before it reads the data: a damaged size must not allocate gigabytes.
      const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
      if (!rows.isInt() || !cols.isInt()) fail("an opencv-matrix needs integer rows and cols");
      const long long n = static_cast<long long>(static_cast<int>(rows)) * static_cast<int>(cols);
      if (n <= 0 || n > static_cast<long long>(data.size())) {
        fail("opencv-matrix rows x cols = " + std::to_string(n) + " but its data holds " + std::to_string(data.size()) +
             " values");
      }
      node >> m;
    }
  } catch (const cv::Exception& e) {
    fail("not a readable opencv-matrix: " + e.err);
  } catch (const std::length_error&) {  // OpenCV sizes its buffer from rows x cols before reading data
    fail("not a readable opencv-matrix: its rows x cols do not fit in memory");
  } catch (const std::bad_alloc&) {
    fail("not a readable opencv-matrix: its rows x cols do not fit in memory");
  }
  if (m.empty()) fail("expected an opencv-matrix (rows, cols, dt, data)");
  if (m.channels() != 1) fail("expected a one-channel matrix, got " + std::to_string(m.channels()) + " channels");
  cv::Mat m64;
  m.convertTo(m64, CV_64F);
  if (!cv::checkRange(m64)) fail("has non-finite values");
  return m64;
}

}  // namespace lightcap
