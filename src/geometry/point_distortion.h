#pragma once
// Feature-point distortion and undistortion (the pipeline undistorts only feature points, as
// Lin et al. do) in three arithmetics with the same OpenCV radial–tangential model as
// CameraModel (SPEC §2):
//   - PointDistortion<double>: the reference (CameraModel itself is the same maths);
//   - PointDistortion<float>: single precision, for FPUs where double is slow;
//   - FixedPointDistortion: integers only, for bit-exact results independent of any FPU.
// All are checked against OpenCV's projectPoints / undistortPoints to 1e-3 px over the whole
// image of both reference cameras (tests/unit/geometry/test_point_distortion_opencv.cpp).
//
// Undistortion is Newton's method on the forward model (OpenCV's default fixed-point iteration
// does not converge in the corners of strongly distorted lenses such as cam-pelican's).
//
// Value types; reentrant.
#include <cstdint>
#include <optional>

#include "geometry/camera_model.h"

namespace deckhand {

template <typename T>
struct Point2 {
  T x = 0, y = 0;
};

template <typename T>
class PointDistortion {
 public:
  explicit PointDistortion(const CameraModel& m) noexcept;

  // Undistorted normalised coordinates (x/z, y/z) → distorted pixel.
  Point2<T> distort(Point2<T> xn) const noexcept;
  // Distorted pixel → undistorted normalised coordinates; nullopt if Newton does not converge.
  std::optional<Point2<T>> undistort(Point2<T> px) const noexcept;
  // Distorted pixel → pixel of the ideal (undistorted) pinhole camera with the same intrinsics.
  std::optional<Point2<T>> undistort_to_pixel(Point2<T> px) const noexcept;

 private:
  Point2<T> distort_normalized(T x, T y) const noexcept;
  T fx_, fy_, cx_, cy_, k1_, k2_, p1_, p2_, k3_;
};

extern template class PointDistortion<float>;
extern template class PointDistortion<double>;

// Integer arithmetic. Pixels are Q16.15 in int32 (±65536 px, 3.1e-5 px steps), normalised
// coordinates Q2.29 (1.9e-9 steps; |x|, |y| up to √2, i.e. 54° off axis), coefficients and
// polynomial accumulators Q8.23 (|k| < 256). Every product is 32 × 32 → 64 bits and every
// division 64 / 32-ish bits, so the results are the same on any CPU, 32 or 64 bit.
class FixedPointDistortion {
 public:
  static constexpr int kPixelBits = 15;
  static constexpr int kNormBits = 29;
  static constexpr int kCoeffBits = 23;

  // nullopt when the camera's intrinsics or coefficients do not fit the formats.
  static std::optional<FixedPointDistortion> create(const CameraModel& m) noexcept;

  // Undistorted normalised (Q2.29) → distorted pixel (Q16.15); false outside the domain.
  bool distort(Point2<std::int32_t> xn, Point2<std::int32_t>& px) const noexcept;
  // Distorted pixel (Q16.15) → undistorted normalised (Q2.29); false if outside the domain or
  // Newton does not bring the residual within 128 LSB (2.4e-7, the forward map's own
  // quantisation is ~30 LSB).
  bool undistort(Point2<std::int32_t> px, Point2<std::int32_t>& xn) const noexcept;

  static std::int32_t pixel_q(double px) noexcept;
  static double pixel_from_q(std::int32_t q) noexcept;
  static std::int32_t norm_q(double xn) noexcept;
  static double norm_from_q(std::int32_t q) noexcept;

 private:
  FixedPointDistortion() = default;
  bool distort_normalized(std::int32_t x, std::int32_t y, std::int32_t& xd,
                          std::int32_t& yd) const noexcept;
  std::int32_t fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;           // Q16.15
  std::int32_t k1_ = 0, k2_ = 0, k3_ = 0, p1_ = 0, p2_ = 0;  // Q8.23
};

}  // namespace deckhand
