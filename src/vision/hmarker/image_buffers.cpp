#include "vision/hmarker/image_buffers.h"

namespace deckhand::hmarker {

ImageView luma_view(const ImageView& image, Plane<std::uint8_t>& scratch) noexcept {
  if (image.format == PixelFormat::kGrey) {
    return image;
  }
  if (is_depth(image.format) || scratch.width() < image.width || scratch.height() < image.height) {
    return {};
  }
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* src = image.row(y);
    std::uint8_t* dst = scratch.row(y);
    if (image.format == PixelFormat::kYuyv) {
      for (int x = 0; x < image.width; ++x) {
        dst[x] = src[2 * x];
      }
    } else {
      for (int x = 0; x < image.width; ++x) {
        const int r = src[3 * x], g = src[3 * x + 1], b = src[3 * x + 2];
        dst[x] = static_cast<std::uint8_t>((77 * r + 150 * g + 29 * b + 128) >> 8);
      }
    }
  }
  ImageView v;
  v.data = scratch.data();
  v.width = image.width;
  v.height = image.height;
  v.stride_bytes = static_cast<std::size_t>(scratch.width());
  v.format = PixelFormat::kGrey;
  return v;
}

}  // namespace deckhand::hmarker
