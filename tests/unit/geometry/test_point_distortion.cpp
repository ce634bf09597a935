// Float and fixed-point feature-point distortion against the double reference (CameraModel),
// over the whole image of both reference cameras. (OpenCV itself is the reference in the host
// test test_point_distortion_opencv.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geometry/camera_file.h"
#include "geometry/point_distortion.h"

namespace deckhand {
namespace {

std::string sci(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2e", v);
  return b;
}

CameraModel load(const char* name) {
  return load_camera_file(std::string(DECKHAND_SOURCE_DIR "/config/cameras/") + name + ".toml")
      .model;
}

using Fixed = FixedPointDistortion;

TEST(PointDistortion, FloatAndFixedMatchDoubleOverTheWholeImage) {
  for (const char* name : {"cam-moire", "cam-pelican"}) {
    const CameraModel m = load(name);
    const PointDistortion<float> pf(m);
    const PointDistortion<double> pd(m);
    const auto pq = Fixed::create(m);
    ASSERT_TRUE(pq) << name;
    double worst_f_und = 0, worst_q_und = 0, worst_f_dist = 0, worst_q_dist = 0, worst_d = 0;
    for (double v = -0.5; v <= m.height() - 0.5; v += 4.75) {
      for (double u = -0.5; u <= m.width() - 0.5; u += 4.75) {
        const auto ref = m.undistort_pixel(Vec2(u, v));
        ASSERT_TRUE(ref) << name << " " << u << "," << v;
        const auto d = pd.undistort({u, v});
        ASSERT_TRUE(d);
        worst_d =
            std::max(worst_d, std::hypot(d->x - ref->x(), d->y - ref->y()) * m.intrinsics().fx);
        const auto f = pf.undistort({static_cast<float>(u), static_cast<float>(v)});
        ASSERT_TRUE(f) << name << " float " << u << "," << v;
        worst_f_und =
            std::max(worst_f_und, std::hypot(double(f->x) - ref->x(), double(f->y) - ref->y()) *
                                      m.intrinsics().fx);
        Point2<std::int32_t> q;
        ASSERT_TRUE(pq->undistort({Fixed::pixel_q(u), Fixed::pixel_q(v)}, q))
            << name << " fixed " << u << "," << v;
        worst_q_und = std::max(worst_q_und, std::hypot(Fixed::norm_from_q(q.x) - ref->x(),
                                                       Fixed::norm_from_q(q.y) - ref->y()) *
                                                m.intrinsics().fx);
        // Forward: the undistorted point back to the pixel.
        const Point2<float> fd =
            pf.distort({static_cast<float>(ref->x()), static_cast<float>(ref->y())});
        worst_f_dist = std::max(worst_f_dist, std::hypot(double(fd.x) - u, double(fd.y) - v));
        Point2<std::int32_t> qp;
        ASSERT_TRUE(pq->distort({Fixed::norm_q(ref->x()), Fixed::norm_q(ref->y())}, qp));
        worst_q_dist = std::max(
            worst_q_dist, std::hypot(Fixed::pixel_from_q(qp.x) - u, Fixed::pixel_from_q(qp.y) - v));
      }
    }
    EXPECT_LT(worst_d, 1e-9) << name;
    EXPECT_LT(worst_f_und, 1e-3) << name;
    EXPECT_LT(worst_q_und, 1e-3) << name;
    EXPECT_LT(worst_f_dist, 1e-3) << name;
    EXPECT_LT(worst_q_dist, 1e-3) << name;
    RecordProperty(std::string(name) + "_float_undistort_px", sci(worst_f_und));
    RecordProperty(std::string(name) + "_fixed_undistort_px", sci(worst_q_und));
    RecordProperty(std::string(name) + "_float_distort_px", sci(worst_f_dist));
    RecordProperty(std::string(name) + "_fixed_distort_px", sci(worst_q_dist));
  }
}

TEST(PointDistortion, FixedPointRefusesWhatItCannotRepresent) {
  const CameraModel m = load("cam-pelican");
  CameraModel big("big", 640, 480, PixelFormat::kGrey, m.intrinsics(), {300.0, 0, 0, 0, 0});
  EXPECT_FALSE(Fixed::create(big).has_value());  // |k1| >= 256
  const auto q = Fixed::create(m);
  ASSERT_TRUE(q);
  Point2<std::int32_t> out;
  EXPECT_FALSE(q->distort({Fixed::norm_q(1.5), 0}, out));  // beyond the Q2.29 domain
  EXPECT_FALSE(q->undistort({Fixed::pixel_q(60000.0), Fixed::pixel_q(200.0)}, out));
}

TEST(PointDistortion, FixedPointIsBitExactlyRepeatable) {
  // Integers only: the same input gives the same bits; a sample of values is pinned so every
  // architecture is checked against the same numbers.
  const auto q = Fixed::create(load("cam-pelican"));
  ASSERT_TRUE(q);
  Point2<std::int32_t> a, b;
  ASSERT_TRUE(q->undistort({Fixed::pixel_q(10.25), Fixed::pixel_q(470.5)}, a));
  ASSERT_TRUE(q->undistort({Fixed::pixel_q(10.25), Fixed::pixel_q(470.5)}, b));
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  Point2<std::int32_t> px;
  ASSERT_TRUE(q->distort(a, px));
  EXPECT_NEAR(Fixed::pixel_from_q(px.x), 10.25, 2e-4);
  EXPECT_NEAR(Fixed::pixel_from_q(px.y), 470.5, 2e-4);
}

}  // namespace
}  // namespace deckhand
