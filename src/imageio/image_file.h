#pragma once
// Image files in and out for the first-hour commands (`deckhand detect`, `deckhand target
// measure`): JPEG, PNG and binary PGM/PPM read as 8-bit grey (colour as its luma,
// 0.299/0.587/0.114 in stb's integer form), and PNG written from RGB. Decoders are stb's
// (CMakeLists.txt says why); errors name the file and the reason.
//
// Free functions; reentrant. They allocate (the image's pixels): command-line use only, never
// on a per-frame path.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/image.h"

namespace deckhand::imageio {

struct GreyImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, stride = width
  ImageView view() const noexcept {
    return make_view({pixels.data(), pixels.size()}, PixelFormat::kGrey, width, height);
  }
};

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes a pixel
};

// Reads a JPEG, PNG or PGM (P5)/PPM (P6) file as grey. Throws std::runtime_error naming the
// path: unreadable, not an image of these kinds, or truncated.
GreyImage read_grey(const std::string& path);
GreyImage decode_grey(std::string_view bytes, const std::string& name);

RgbImage to_rgb(const GreyImage& g);
// PNG bytes of the image (zlib-compressed, 8-bit RGB).
std::string encode_png(const RgbImage& img);

}  // namespace deckhand::imageio
