// YUV4MPEG2 reader of the files source (edge/source/y4m_reader.h).
#include "edge/source/y4m_reader.h"

#include <cstring>
#include <sstream>

namespace lightcap::edge {
namespace {

bool Fail(std::string* why, const std::string& text) {
  *why = text;
  return false;
}

// One line up to '\n' (excluded), at most `limit` bytes; false at end of file or when longer.
bool ReadLine(std::FILE* f, std::string* line, std::size_t limit) {
  line->clear();
  for (int c; (c = std::fgetc(f)) != EOF;) {
    if (c == '\n') return true;
    if (line->size() >= limit) return false;
    line->push_back(static_cast<char>(c));
  }
  return false;
}

}  // namespace

bool Y4mReader::Open(const std::string& path, std::string* why) {
  path_ = path;
  file_.reset(std::fopen(path.c_str(), "rb"));
  if (!file_) return Fail(why, "files source: " + path + ": " + std::strerror(errno));
  std::string header;
  if (!ReadLine(file_.get(), &header, 4096) || header.rfind("YUV4MPEG2", 0) != 0) {
    return Fail(why, "files source: " + path + ": not a YUV4MPEG2 file (no 'YUV4MPEG2' header line)");
  }
  std::istringstream in(header.substr(9));
  std::string colourspace = "420jpeg";
  for (std::string token; in >> token;) {
    const char tag = token[0];
    const std::string value = token.substr(1);
    try {
      if (tag == 'W') width_ = std::stoi(value);
      if (tag == 'H') height_ = std::stoi(value);
    } catch (const std::exception&) {
      return Fail(why, "files source: " + path + ": header field " + token + " is not a number");
    }
    if (tag == 'C') colourspace = value;
  }
  if (width_ <= 0 || height_ <= 0 || width_ % 2 != 0 || height_ % 2 != 0 || width_ > 16384 || height_ > 16384) {
    return Fail(why, "files source: " + path + ": header W/H " + std::to_string(width_) + "x" +
                         std::to_string(height_) + " must be even, > 0 and ≤ 16384");
  }
  if (colourspace == "420jpeg" || colourspace == "420") {
    siting_ = ChromaSiting::kCentre;
  } else if (colourspace == "420mpeg2") {
    siting_ = ChromaSiting::kLeft;
  } else if (colourspace == "420paldv") {
    siting_ = ChromaSiting::kTopLeft;
  } else {
    return Fail(why, "files source: " + path + ": header colourspace C" + colourspace +
                         " is not 8-bit 4:2:0 (allowed: C420jpeg, C420, C420mpeg2, C420paldv)");
  }
  data_start_ = std::ftell(file_.get());
  planes_.resize(static_cast<std::size_t>(width_) * height_ * 3 / 2);
  return true;
}

void Y4mReader::Rewind() {
  if (file_) std::fseek(file_.get(), data_start_, SEEK_SET);
}

Y4mReader::Status Y4mReader::Read(PixelFormat format, Frame* frame, std::string* why) {
  std::string marker;
  if (!ReadLine(file_.get(), &marker, 1024)) {
    if (marker.empty() && std::feof(file_.get())) return Status::kEnd;
    *why = "files source: " + path_ + ": bad frame marker (expected 'FRAME')";
    return Status::kError;
  }
  if (marker.rfind("FRAME", 0) != 0) {
    *why = "files source: " + path_ + ": bad frame marker '" + marker.substr(0, 16) + "' (expected 'FRAME')";
    return Status::kError;
  }
  if (std::fread(planes_.data(), 1, planes_.size(), file_.get()) != planes_.size()) {
    *why = "files source: " + path_ + ": truncated frame (the file ends inside it)";
    return Status::kError;
  }
  frame->AllocatePacked(format, width_, height_);
  frame->chroma_siting = siting_;
  const std::size_t luma = static_cast<std::size_t>(width_) * height_, quarter = luma / 4;
  uint8_t* out = frame->storage.data();
  const auto* in = reinterpret_cast<const uint8_t*>(planes_.data());
  if (format == PixelFormat::kI420) {
    std::memcpy(out, in, luma + 2 * quarter);
  } else {
    std::memcpy(out, in, luma);
    for (std::size_t i = 0; i < quarter; ++i) {
      out[luma + 2 * i] = in[luma + i];
      out[luma + 2 * i + 1] = in[luma + quarter + i];
    }
  }
  return Status::kFrame;
}

}  // namespace lightcap::edge
