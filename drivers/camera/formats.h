#pragma once
// Pixel-format and frame-rate negotiation logic, free of the kernel so it is unit-tested on
// the host: fourcc <-> PixelFormat, what a device offers, why a request is refused, frame
// interval fractions. Reentrant.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/image.h"

namespace deckhand::camera {

// V4L2_PIX_FMT_GREY, _YUYV, _RGB24 ("RGB3"); _Y16 ("Y16 "), _Z16 ("Z16 ") for depth.
std::uint32_t fourcc_of(PixelFormat f) noexcept;
// The deckhand format for a fourcc, or nullopt for any other (NV12, MJPG, ...).
std::optional<PixelFormat> pixel_format_of(std::uint32_t code) noexcept;
// "YUYV"; non-printable bytes as '?', and "-BE" for V4L2's big-endian flag.
std::string fourcc_text(std::uint32_t code);
// "GREY", "YUYV", "RGB24" or "RGB3" (both RGB24), "Y16", "Z16", and any other four characters
// ("NV12") as a fourcc the device may be asked for; case-sensitive beyond the three deckhand names.
std::optional<std::uint32_t> parse_fourcc(std::string_view text) noexcept;

struct OfferedFormat {
  std::uint32_t fourcc = 0;
  std::array<char, 32> description{};  // v4l2_fmtdesc.description, NUL-terminated
};

// The device's VIDIOC_ENUM_FMT list, in a fixed array: it is read again on every reconnect,
// where nothing may allocate.
struct FormatOffer {
  static constexpr std::size_t kMax = 64;
  std::array<OfferedFormat, kMax> formats{};
  std::size_t count = 0;

  bool offers(std::uint32_t code) const noexcept;
  void add(std::uint32_t code, const char* description) noexcept;
};

// True when deckhand reads `wanted` and the device offers it.
bool acceptable(const FormatOffer& offer, std::uint32_t wanted) noexcept;
// Why `wanted` is refused on `device`: names it, what deckhand reads and the device's list.
std::string format_refusal(const FormatOffer& offer, std::uint32_t wanted, std::string_view device);

// A frame interval (seconds per frame) as V4L2's v4l2_fract.
struct FrameInterval {
  std::uint32_t numerator = 0;
  std::uint32_t denominator = 0;
  bool valid() const noexcept { return numerator != 0 && denominator != 0; }
  double fps() const noexcept {
    return valid() ? static_cast<double>(denominator) / static_cast<double>(numerator) : 0.0;
  }
};
// 30 -> 1/30, 29.97 -> 100/2997 (reduced); fps <= 0 -> invalid.
FrameInterval interval_for_fps(double fps) noexcept;

}  // namespace deckhand::camera
