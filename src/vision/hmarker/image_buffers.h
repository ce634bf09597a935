#pragma once
// Owned, fixed-size image planes for the detector's working buffers (allocated once at
// construction) and the integer rectangle the stages work in. Value types; reentrant.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "core/image.h"

namespace deckhand::hmarker {

// Half-open pixel rectangle [x0, x1) × [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const noexcept { return x1 - x0; }
  int height() const noexcept { return y1 - y0; }
  bool empty() const noexcept { return x1 <= x0 || y1 <= y0; }
  bool contains(double x, double y) const noexcept {
    return x >= x0 && y >= y0 && x < x1 && y < y1;
  }
  PixelRect clipped(int w, int h) const noexcept {
    return {std::clamp(x0, 0, w), std::clamp(y0, 0, h), std::clamp(x1, 0, w), std::clamp(y1, 0, h)};
  }
  static PixelRect full(int w, int h) noexcept { return {0, 0, w, h}; }
};

template <typename T>
class Plane {
 public:
  Plane() = default;
  Plane(int width, int height)
      : data_(std::make_unique<T[]>(static_cast<std::size_t>(width) * height)),
        width_(width),
        height_(height) {
    std::fill_n(data_.get(), static_cast<std::size_t>(width) * height, T{});
  }
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  T* row(int y) noexcept { return data_.get() + static_cast<std::size_t>(y) * width_; }
  const T* row(int y) const noexcept { return data_.get() + static_cast<std::size_t>(y) * width_; }
  T& at(int x, int y) noexcept { return row(y)[x]; }
  T at(int x, int y) const noexcept { return row(y)[x]; }
  T* data() noexcept { return data_.get(); }
  const T* data() const noexcept { return data_.get(); }

 private:
  std::unique_ptr<T[]> data_;
  int width_ = 0;
  int height_ = 0;
};

// A GREY view of `image`: the same memory when it is GREY, else the luma copied into `scratch`
// (YUYV: every other byte; RGB24: BT.601 integer luma). `scratch` must be at least as large as
// the image. Never allocates.
ImageView luma_view(const ImageView& image, Plane<std::uint8_t>& scratch) noexcept;

}  // namespace deckhand::hmarker
