// det_math against libm: the deterministic functions must also be accurate.
#include <gtest/gtest.h>

#include <cmath>

#include "render/det_math.h"
#include "render/random.h"

namespace deckhand::render {
namespace {

double rel_err(double a, double b) {
  return b == 0 ? std::fabs(a) : std::fabs(a - b) / std::fabs(b);
}

TEST(DetMath, ExpMatchesLibmToAFewUlp) {
  Xoshiro256 rng(7);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = rng.uniform(-700.0, 700.0) * (i % 2 ? 1.0 : 0.01);
    worst = std::max(worst, rel_err(det::exp(x), std::exp(x)));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(det::exp(0.0), 1.0);
  EXPECT_TRUE(std::isinf(det::exp(710.0)));
  EXPECT_EQ(det::exp(-746.0), 0.0);
}

TEST(DetMath, LogMatchesLibmToAFewUlp) {
  Xoshiro256 rng(8);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = std::ldexp(rng.uniform(0.5, 1.0), static_cast<int>(rng.uniform(-60, 60)));
    const double ref = std::log(x);
    worst = std::max(worst, std::fabs(det::log(x) - ref) / std::max(1.0, std::fabs(ref)));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_EQ(det::log(1.0), 0.0);
  EXPECT_TRUE(std::isnan(det::log(-1.0)));
  EXPECT_TRUE(std::isinf(det::log(0.0)));
}

TEST(DetMath, PowAndTrig) {
  Xoshiro256 rng(9);
  double worst_pow = 0, worst_trig = 0, worst_pi = 0;
  for (int i = 0; i < 100000; ++i) {
    const double x = rng.uniform(1e-4, 1.0), y = rng.uniform(0.2, 5.0);
    worst_pow = std::max(worst_pow, rel_err(det::pow(x, y), std::pow(x, y)));
    const double a = rng.uniform(-50.0, 50.0);
    worst_trig = std::max(worst_trig, std::fabs(det::sin(a) - std::sin(a)));
    worst_trig = std::max(worst_trig, std::fabs(det::cos(a) - std::cos(a)));
    const double p = rng.uniform(-1000.0, 1000.0);
    double s = 0, c = 0;
    det::sincos_pi(p, s, c);
    const double r = p - std::round(p);  // exact, so libm's reference is exact to its own ulp
    const double sign = std::fmod(std::round(p), 2.0) == 0 ? 1.0 : -1.0;
    worst_pi = std::max(worst_pi, std::fabs(s - sign * std::sin(M_PI * r)));
    worst_pi = std::max(worst_pi, std::fabs(c - sign * std::cos(M_PI * r)));
  }
  EXPECT_LT(worst_pow, 2e-14);
  EXPECT_LT(worst_trig, 1e-15);
  EXPECT_LT(worst_pi, 1e-15);
}

TEST(DetMath, FloorFast) {
  for (double x : {-2.5, -2.0, -1e-300, -0.0, 0.0, 0.3, 1.0, 7.9999999, 1e15 + 0.5, -1e15 - 0.5}) {
    EXPECT_EQ(det::floor_fast(x), std::floor(x)) << x;
  }
}

}  // namespace
}  // namespace deckhand::render
