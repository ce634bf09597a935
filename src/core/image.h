#pragma once
// Pixel formats of SPEC §5 and a non-owning view of one frame. Value types, reentrant.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace deckhand {

// GREY, YUYV and RGB24 are the image formats of SPEC §5 (the main camera). Y16 and Z16 are the
// 16-bit little-endian depth formats of time-of-flight modules (docs/tof.md): captured and
// dumped like the others, never handed to an image estimator.
enum class PixelFormat : std::uint8_t { kGrey, kYuyv, kRgb24, kY16, kZ16 };

constexpr bool is_depth(PixelFormat f) noexcept {
  return f == PixelFormat::kY16 || f == PixelFormat::kZ16;
}

constexpr std::string_view to_string(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::kGrey: return "GREY";
    case PixelFormat::kYuyv: return "YUYV";
    case PixelFormat::kRgb24: return "RGB24";
    case PixelFormat::kY16: return "Y16";
    case PixelFormat::kZ16: return "Z16";
  }
  return "?";
}
// The image formats only, in their V4L2 fourcc spellings (GREY, YUYV, RGB24/RGB3),
// case-insensitive: every caller asks for a main-camera format. Depth: parse_depth_format.
std::optional<PixelFormat> parse_pixel_format(std::string_view text) noexcept;
// "Y16" or "Z16", case-insensitive.
std::optional<PixelFormat> parse_depth_format(std::string_view text) noexcept;

// Bytes per pixel in a packed row; YUYV is 2 (4 bytes per pixel pair).
constexpr std::size_t bytes_per_pixel(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::kGrey: return 1;
    case PixelFormat::kYuyv: return 2;
    case PixelFormat::kRgb24: return 3;
    case PixelFormat::kY16:
    case PixelFormat::kZ16: return 2;
  }
  return 0;
}
constexpr std::size_t frame_bytes(PixelFormat f, int width, int height) noexcept {
  return bytes_per_pixel(f) * static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
}

struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::size_t stride_bytes = 0;  // bytes from one row to the next
  PixelFormat format = PixelFormat::kGrey;

  const std::uint8_t* row(int y) const noexcept {
    return data + static_cast<std::size_t>(y) * stride_bytes;
  }
  bool valid() const noexcept { return data != nullptr && width > 0 && height > 0; }
};

inline ImageView make_view(std::span<const std::uint8_t> bytes, PixelFormat f, int width,
                           int height) noexcept {
  ImageView v;
  v.data = bytes.data();
  v.width = width;
  v.height = height;
  v.stride_bytes = bytes_per_pixel(f) * static_cast<std::size_t>(width);
  v.format = f;
  return v;
}

}  // namespace deckhand
