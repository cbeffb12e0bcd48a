// Frame layout helpers and the detector-less FrameInfoProcessor.
#include "edge/source/frame.h"

namespace lightcap::edge {

const char* PixelFormatName(PixelFormat format) {
  switch (format) {
    case PixelFormat::kNv12:
      return "nv12";
    case PixelFormat::kI420:
      return "i420";
    case PixelFormat::kBgr:
      return "bgr";
  }
  return "unknown";
}

FramePlane Frame::plane(int i) const {
  FramePlane p;
  if (i < 0 || i >= num_planes()) return p;
  p.data = storage.data() + plane_offset[static_cast<size_t>(i)];
  p.stride = plane_stride[static_cast<size_t>(i)];
  switch (format) {
    case PixelFormat::kNv12:
      p.row_bytes = width;
      p.rows = i == 0 ? height : height / 2;
      break;
    case PixelFormat::kI420:
      p.row_bytes = i == 0 ? width : width / 2;
      p.rows = i == 0 ? height : height / 2;
      break;
    case PixelFormat::kBgr:
      p.row_bytes = 3 * width;
      p.rows = height;
      break;
  }
  return p;
}

void Frame::AllocatePacked(PixelFormat pixel_format, int frame_width, int frame_height) {
  format = pixel_format;
  width = frame_width;
  height = frame_height;
  const size_t luma = static_cast<size_t>(width) * static_cast<size_t>(height);
  plane_offset = {0, 0, 0};
  plane_stride = {0, 0, 0};
  switch (format) {
    case PixelFormat::kNv12:
      storage.resize(luma + luma / 2);
      plane_offset[1] = luma;
      plane_stride = {width, width, 0};
      break;
    case PixelFormat::kI420:
      storage.resize(luma + luma / 2);
      plane_offset[1] = luma;
      plane_offset[2] = luma + luma / 4;
      plane_stride = {width, width / 2, width / 2};
      break;
    case PixelFormat::kBgr:
      storage.resize(3 * luma);
      plane_stride = {3 * width, 0, 0};
      break;
  }
}

void FillFrameInfo(const Frame& frame, v1::FeatureFrame* out) {
  out->set_frame_index(frame.frame_index);
  out->mutable_image_size()->set_width(static_cast<uint32_t>(frame.width));
  out->mutable_image_size()->set_height(static_cast<uint32_t>(frame.height));
  out->set_exposure_us(frame.exposure_us);
  out->set_analogue_gain(frame.analogue_gain);
}

bool FrameInfoProcessor::Process(const Frame& frame, const ProcessorSettings&, v1::FeatureFrame* out, std::string*) {
  FillFrameInfo(frame, out);
  return true;
}

}  // namespace lightcap::edge
