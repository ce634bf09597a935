#pragma once
// Pinhole camera with OpenCV's radial–tangential distortion (SPEC §2): intrinsics fx fy cx cy
// in pixels (pixel centres at integer coordinates, (0,0) = centre of the top-left pixel) and
// k1 k2 p1 p2 k3. Value type; reentrant.
#include <optional>
#include <string>

#include "core/image.h"
#include "geometry/pose.h"

namespace deckhand {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool is_zero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

class CameraModel {
 public:
  CameraModel() = default;
  CameraModel(std::string name, int width, int height, PixelFormat format, Intrinsics k,
              Distortion d);

  const std::string& name() const noexcept { return name_; }
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  PixelFormat pixel_format() const noexcept { return format_; }
  const Intrinsics& intrinsics() const noexcept { return k_; }
  const Distortion& distortion() const noexcept { return d_; }

  // Normalised (x/z, y/z) → distorted normalised, OpenCV's model exactly.
  Vec2 distort_normalized(const Vec2& xn) const noexcept;
  // Inverse of distort_normalized by Newton's method (converges to ~1e-15 in a few steps over
  // the whole image for both reference cameras; the fixed-point iteration OpenCV uses by
  // default does not for strong distortion). nullopt if it fails to converge.
  std::optional<Vec2> undistort_normalized(const Vec2& xd) const noexcept;

  // Camera-frame point → pixel (distorted). nullopt behind the camera (z <= 0).
  std::optional<Vec2> project(const Vec3& p_C) const noexcept;
  // Pixel → normalised undistorted coordinates (the ray is (x, y, 1)).
  std::optional<Vec2> undistort_pixel(const Vec2& px) const noexcept;
  Vec2 normalized_to_pixel(const Vec2& xn_distorted) const noexcept {
    return {k_.fx * xn_distorted.x() + k_.cx, k_.fy * xn_distorted.y() + k_.cy};
  }
  Vec2 pixel_to_normalized(const Vec2& px) const noexcept {
    return {(px.x() - k_.cx) / k_.fx, (px.y() - k_.cy) / k_.fy};
  }
  bool in_image(const Vec2& px, double margin = 0.0) const noexcept {
    return px.x() >= -0.5 + margin && px.y() >= -0.5 + margin && px.x() <= width_ - 0.5 - margin &&
           px.y() <= height_ - 0.5 - margin;
  }
  // Replaces the image size (e.g. --size on the command line); intrinsics are kept.
  void set_size(int width, int height) noexcept {
    width_ = width;
    height_ = height;
  }
  void set_pixel_format(PixelFormat f) noexcept { format_ = f; }
  // Replaces the pixel grid (a crop or a resampled patch of the same lens: the distortion,
  // which acts on normalised coordinates, is unchanged).
  void set_intrinsics(const Intrinsics& k) noexcept { k_ = k; }

 private:
  std::string name_;
  int width_ = 0;
  int height_ = 0;
  PixelFormat format_ = PixelFormat::kGrey;
  Intrinsics k_;
  Distortion d_;
};

}  // namespace deckhand
