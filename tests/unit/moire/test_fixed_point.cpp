// Deterministic elementary functions, the Q15 twiddle table and the CORDIC arctangent, each
// against libm as the independent reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "vision/moire/det_math.h"
#include "vision/moire/fixed_point.h"

namespace deckhand::moire {
namespace {

static_assert(det_atan2(1.0, 1.0) > 0.785398 && det_atan2(1.0, 1.0) < 0.785399);
static_assert(det_cos(0.0) == 1.0);

TEST(DetMath, SinCosMatchLibmOverManyTurns) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-200.0, 200.0);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = u(rng);
    const SinCos sc = det_sincos(x);
    worst = std::max({worst, std::abs(sc.sin - std::sin(x)), std::abs(sc.cos - std::cos(x))});
  }
  EXPECT_LT(worst, 2e-15);
}

TEST(DetMath, Atan2MatchesLibmInEveryQuadrant) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double y = u(rng), x = u(rng);
    worst = std::max(worst, std::abs(det_atan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 2e-15);
  EXPECT_EQ(det_atan2(0.0, -1.0), kDetPi);
  EXPECT_EQ(det_atan2(0.0, 0.0), 0.0);
  EXPECT_NEAR(det_atan2(-1.0, 0.0), -kDetHalfPi, 1e-16);
}

TEST(DetMath, AsinAndPowMatchLibm) {
  for (double x = -1.0; x <= 1.0; x += 1.0 / 1024) {
    EXPECT_NEAR(det_asin(x), std::asin(x), 3e-15) << x;
  }
  for (double g : {0.4545, 1.0, 1.8, 2.2, 2.4}) {
    for (int i = 0; i <= 255; ++i) {
      const double x = i / 255.0;
      EXPECT_NEAR(det_pow_unit(x, g), std::pow(x, g), 2e-14) << x << "^" << g;
    }
  }
}

TEST(DetMath, WrapPiMatchesRemainder) {
  for (double a = -40.0; a < 40.0; a += 0.0137) {
    const double w = det_wrap_pi(a);
    EXPECT_GT(w, -kDetPi);
    EXPECT_LE(w, kDetPi);
    EXPECT_NEAR(std::remainder(a - w, 2.0 * kDetPi), 0.0, 1e-12);
  }
}

TEST(FixedPoint, TurnsRoundTrip) {
  for (double a = -3.1; a < 3.1; a += 0.01) {
    EXPECT_NEAR(rad_from_turns(turns_from_rad(a)), a, 2e-9);
  }
  EXPECT_EQ(turns_from_rad(kDetPi / 2), 0x40000000u);
  EXPECT_EQ(turns_from_rad(-kDetPi / 2), 0xC0000000u);
}

TEST(FixedPoint, TwiddleTableIsQ15CosineWithZeroMeanError) {
  double worst = 0, mean_sin_err = 0;
  const int n = 1 << 16;
  for (int i = 0; i < n; ++i) {
    const Turns t = static_cast<Turns>(static_cast<std::uint64_t>(i) << 16);
    const double a = t * kRadPerTurn;
    worst = std::max(worst, std::abs(cos_q15(t) / 32767.0 - std::cos(a)));
    mean_sin_err += sin_q15(t) / 32767.0 - std::sin(a);
  }
  // 12-bit table: the worst error is half a step in phase (π/4096) plus Q15 rounding.
  EXPECT_LT(worst, 8e-4);
  EXPECT_LT(std::abs(mean_sin_err / n), 1e-6);  // rounded index: no systematic phase lag
}

TEST(Cordic, MatchesAtan2ForAnyMagnitude) {
  std::mt19937_64 rng(3);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const int bits = 1 + static_cast<int>(rng() % 61);
    const std::int64_t lim = std::int64_t{1} << bits;
    std::uniform_int_distribution<std::int64_t> u(-lim, lim);
    const std::int64_t y = u(rng), x = u(rng);
    if (x == 0 && y == 0) {
      continue;
    }
    const double ref = std::atan2(static_cast<double>(y), static_cast<double>(x));
    const double got = rad_from_turns(static_cast<Turns>(cordic_atan2_turns(y, x)));
    double err = std::abs(std::remainder(got - ref, 2.0 * kDetPi));
    // Tiny vectors carry only as much direction as their integers do.
    if (bits > 12) {
      worst = std::max(worst, err);
    } else {
      EXPECT_LT(err, 2.0 / static_cast<double>(lim) + 1e-8) << y << "," << x;
    }
  }
  EXPECT_LT(worst, 3e-9);
  EXPECT_EQ(cordic_atan2_turns(0, 0), 0);
  EXPECT_EQ(cordic_atan2_turns(0, -5), INT32_MIN);  // π
}

}  // namespace
}  // namespace deckhand::moire
