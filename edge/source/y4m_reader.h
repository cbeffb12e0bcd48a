// YUV4MPEG2 (.y4m) files of 4:2:0 frames for the files source: raw Y'CbCr as a camera or an encoder made it,
// with the chroma siting the header names (docs/edge.md "Chroma siting"), no BGR round trip.
//
// Header "YUV4MPEG2 W<w> H<h> ... [C<colourspace>]": C420jpeg (or C420, or none) = centre siting, C420mpeg2 =
// left, C420paldv = top-left; any other colourspace (4:2:2, 4:4:4, mono, high bit depth) is refused. Frames are
// "FRAME[ params]\n" + Y (w·h) + Cb + Cr (w/2 · h/2 each). The Y'CbCr matrix is not in the format: it is
// edge.yaml's detector.yuv_matrix.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "common/image/yuv.h"
#include "edge/source/frame.h"

namespace lightcap::edge {

class Y4mReader {
 public:
  // Opens and parses the header; false + *why naming the file and the field.
  [[nodiscard]] bool Open(const std::string& path, std::string* why);
  enum class Status { kFrame, kEnd, kError };
  // The next frame into *frame as `format` (kNv12 or kI420), its chroma_siting set; kEnd at the end of the file,
  // kError + *why for a truncated frame or a bad frame marker.
  [[nodiscard]] Status Read(PixelFormat format, Frame* frame, std::string* why);
  // Back to the first frame (loop).
  void Rewind();
  int width() const { return width_; }
  int height() const { return height_; }
  ChromaSiting siting() const { return siting_; }

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
  std::string path_;
  long data_start_ = 0;
  int width_ = 0, height_ = 0;
  ChromaSiting siting_ = ChromaSiting::kCentre;
  std::string planes_;  // one frame's I420 bytes
};

}  // namespace lightcap::edge
