#include "core/image.h"

#include <cctype>

namespace deckhand {

namespace {
bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::toupper(static_cast<unsigned char>(a[i])) !=
        std::toupper(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}
}  // namespace

std::optional<PixelFormat> parse_pixel_format(std::string_view text) noexcept {
  if (iequals(text, "GREY") || iequals(text, "GRAY") || iequals(text, "Y8")) {
    return PixelFormat::kGrey;
  }
  if (iequals(text, "YUYV") || iequals(text, "YUY2")) {
    return PixelFormat::kYuyv;
  }
  if (iequals(text, "RGB24") || iequals(text, "RGB3")) {
    return PixelFormat::kRgb24;
  }
  return std::nullopt;
}

std::optional<PixelFormat> parse_depth_format(std::string_view text) noexcept {
  if (iequals(text, "Y16")) {
    return PixelFormat::kY16;
  }
  if (iequals(text, "Z16")) {
    return PixelFormat::kZ16;
  }
  return std::nullopt;
}

}  // namespace deckhand
