#include <gtest/gtest.h>

#include <cmath>

#include "core/alloc_counter.h"
#include "test_util.h"
#include "vision/hmarker/edlines.h"

namespace deckhand::hmarker {
namespace {

using test::GreyImage;

std::vector<Vec2> rotated_square(Vec2 c, double half, double angle) {
  std::vector<Vec2> p;
  for (int k = 0; k < 4; ++k) {
    const double a = angle + kPi / 4 + k * kPi / 2;
    p.push_back(c + std::sqrt(2.0) * half * Vec2(std::cos(a), std::sin(a)));
  }
  return p;
}

double distance_to_line(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = (b - a).normalized();
  const Vec2 n{-d.y(), d.x()};
  return std::abs(n.dot(p - a));
}

TEST(EdLines, FindsTheFourSidesOfASquare) {
  GreyImage img(320, 240, 50);
  const auto sq = rotated_square({160, 120}, 60, deg_to_rad(17));
  test::fill_polygon(img, sq, 200);
  test::add_noise(img, 3.0, 1);
  EdLinesDetector det(320, 240);
  BoundedVector<LineSegment> segs(512);
  det.detect(img.view(), PixelRect::full(320, 240), segs);
  int long_ones = 0;
  for (const auto& s : segs) {
    if (s.length_px < 80) {
      continue;
    }
    ++long_ones;
    // Each long segment lies on one side, within a small fraction of a pixel.
    double best = 1e9;
    int side = -1;
    for (int k = 0; k < 4; ++k) {
      const double d = std::max(distance_to_line(s.p0, sq[k], sq[(k + 1) % 4]),
                                distance_to_line(s.p1, sq[k], sq[(k + 1) % 4]));
      if (d < best) {
        best = d;
        side = k;
      }
    }
    EXPECT_LT(best, 0.6) << "segment " << s.p0.transpose() << " -> " << s.p1.transpose();
    // Normal points from dark to light: toward the square's centre.
    const Vec2 to_centre = Vec2(160, 120) - s.mid();
    EXPECT_GT(s.normal.dot(to_centre), 0) << "side " << side;
    EXPECT_GE(s.aligned, det.min_aligned(static_cast<int>(s.length_px + 0.5) + 1));
  }
  EXPECT_EQ(long_ones, 4);
}

TEST(EdLines, PureNoiseGivesAlmostNoValidatedSegments) {
  // The a-contrario bound: fewer than ~1 false segment expected per image of noise.
  int validated = 0, unvalidated = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    GreyImage img(320, 240, 128);
    test::add_noise(img, 25.0, seed);
    EdLinesParams p;
    p.gradient_threshold = 8;  // let noise through to the validation step
    p.anchor_threshold = 2;
    EdLinesDetector det(320, 240, p);
    BoundedVector<LineSegment> segs(4096);
    validated += static_cast<int>(det.detect(img.view(), PixelRect::full(320, 240), segs));
    p.validate = false;
    EdLinesDetector raw(320, 240, p);
    unvalidated += static_cast<int>(raw.detect(img.view(), PixelRect::full(320, 240), segs));
  }
  EXPECT_LE(validated, 3);
  EXPECT_GT(unvalidated, 10 * std::max(validated, 1));
}

TEST(EdLines, TablesMatchAnIndependentBinomialTail) {
  const int W = 752, H = 480;
  EdLinesDetector det(W, H);
  const double p = 0.125;
  const double log_tests = 2 * std::log(double(W) * H);
  auto log_tail = [&](int n, int k) {
    // log P[Bin(n,p) >= k] by log-sum-exp over lgamma terms (independent of the product code).
    double m = -1e300;
    std::vector<double> t;
    for (int i = k; i <= n; ++i) {
      const double l = std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                       i * std::log(p) + (n - i) * std::log(1 - p);
      t.push_back(l);
      m = std::max(m, l);
    }
    double s = 0;
    for (double l : t) {
      s += std::exp(l - m);
    }
    return m + std::log(s);
  };
  for (int n : {14, 20, 40, 100, 300, 800}) {
    const int k = det.min_aligned(n);
    ASSERT_LE(k, n);
    EXPECT_LE(log_tests + log_tail(n, k), 1e-9) << n;
    EXPECT_GT(log_tests + log_tail(n, k - 1), -1e-9) << n;
  }
  // Shortest meaningful segment: all n aligned, (W·H)² pⁿ ≤ 1.
  const int n_min = static_cast<int>(std::ceil(log_tests / -std::log(p)));
  EXPECT_EQ(det.min_length_px(), n_min);
}

TEST(EdLines, DetectDoesNotAllocate) {
  GreyImage img(752, 480, 40);
  test::fill_polygon(img, rotated_square({300, 240}, 90, 0.3), 220);
  test::add_noise(img, 4.0, 2);
  EdLinesDetector det(752, 480);
  BoundedVector<LineSegment> segs(4096);
  det.detect(img.view(), PixelRect::full(752, 480), segs);
  ASSERT_TRUE(allocation_counter_active());
  AllocationScope scope;
  det.detect(img.view(), PixelRect::full(752, 480), segs);
  det.detect(img.view(), PixelRect{100, 100, 500, 400}, segs);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GE(segs.size(), 4u);
}

TEST(EdLines, RoiRestrictsTheSearch) {
  GreyImage img(320, 240, 50);
  test::fill_polygon(img, rotated_square({80, 120}, 40, 0.2), 200);
  test::fill_polygon(img, rotated_square({240, 120}, 40, 0.5), 200);
  EdLinesDetector det(320, 240);
  BoundedVector<LineSegment> segs(512);
  det.detect(img.view(), PixelRect{160, 0, 320, 240}, segs);
  ASSERT_GE(segs.size(), 4u);
  for (const auto& s : segs) {
    EXPECT_GT(std::min(s.p0.x(), s.p1.x()), 160);
  }
}

}  // namespace
}  // namespace deckhand::hmarker
