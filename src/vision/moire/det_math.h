#pragma once
// Deterministic elementary functions for everything that reaches replay output.
//
// Why: SPEC §6 wants byte-identical output on every build, but libm's sin/cos/atan2 are not
// correctly rounded and glibc picks FMA variants at run time on some x86-64 CPUs, so the last
// bit of a result may differ between the build machine, an Atom and an ARM board. These
// versions use only + - * / and sqrt (IEEE-exact with -ffp-contract=off), so they give the same
// bits everywhere. Accuracy is a few ulp, far below anything the estimator resolves. They are
// constexpr, so tables built from them at compile time are identical too.
//
// Free functions; reentrant.
#include <type_traits>

namespace deckhand::moire {

inline constexpr double kDetPi = 3.14159265358979323846;
inline constexpr double kDetHalfPi = 1.57079632679489661923;

constexpr double det_abs(double x) noexcept {
  return x < 0 ? -x : x;
}

// Newton square root for constant evaluation; std::sqrt (correctly rounded) at run time.
double det_sqrt_runtime(double x) noexcept;
constexpr double det_sqrt(double x) noexcept {
  if (!std::is_constant_evaluated()) {
    return det_sqrt_runtime(x);
  }
  if (x <= 0) {
    return 0;
  }
  double r = x > 1 ? x : 1;
  for (int i = 0; i < 200; ++i) {
    const double next = 0.5 * (r + x / r);
    if (next == r) {
      break;
    }
    r = next;
  }
  return r;
}

// sin and cos of |x| <= pi/4 by their Taylor series (error < 1e-19 before rounding).
constexpr double det_sin_small(double x) noexcept {
  const double x2 = x * x;
  double p = 1.0 / 355687428096000.0;  // 1/17!
  p = p * x2 - 1.0 / 1307674368000.0;  // 1/15!
  p = p * x2 + 1.0 / 6227020800.0;
  p = p * x2 - 1.0 / 39916800.0;
  p = p * x2 + 1.0 / 362880.0;
  p = p * x2 - 1.0 / 5040.0;
  p = p * x2 + 1.0 / 120.0;
  p = p * x2 - 1.0 / 6.0;
  return x + x * x2 * p;
}
constexpr double det_cos_small(double x) noexcept {
  const double x2 = x * x;
  double p = 1.0 / 6402373705728000.0;  // 1/18!
  p = p * x2 - 1.0 / 20922789888000.0;  // 1/16!
  p = p * x2 + 1.0 / 87178291200.0;
  p = p * x2 - 1.0 / 479001600.0;
  p = p * x2 + 1.0 / 3628800.0;
  p = p * x2 - 1.0 / 40320.0;
  p = p * x2 + 1.0 / 720.0;
  p = p * x2 - 1.0 / 24.0;
  p = p * x2 + 0.5;
  return 1.0 - x2 * p;
}

struct SinCos {
  double sin = 0;
  double cos = 1;
};

// Cody–Waite reduction by pi/2 with a three-part constant: exact enough for |x| < 1e6.
constexpr SinCos det_sincos(double x) noexcept {
  constexpr double kP1 = 1.57079632673412561417e+00;  // pi/2 in 33 + 33 + 53 bits (fdlibm)
  constexpr double kP2 = 6.07710050630396597660e-11;
  constexpr double kP3 = 2.02226624871116645580e-21;
  const double q = x * (2.0 / kDetPi);
  const double qr = q < 0 ? -static_cast<double>(static_cast<long long>(-q + 0.5))
                          : static_cast<double>(static_cast<long long>(q + 0.5));
  const double r = ((x - qr * kP1) - qr * kP2) - qr * kP3;
  const double s = det_sin_small(r), c = det_cos_small(r);
  const long long k = static_cast<long long>(qr);
  switch (((k % 4) + 4) % 4) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}
constexpr double det_sin(double x) noexcept {
  return det_sincos(x).sin;
}
constexpr double det_cos(double x) noexcept {
  return det_sincos(x).cos;
}

// atan on [0, 1]: three argument halvings (atan x = 2 atan(x / (1 + sqrt(1 + x²)))) bring x
// below 0.1, where ten Taylor terms leave < 1e-19.
constexpr double det_atan_unit(double x) noexcept {
  for (int i = 0; i < 3; ++i) {
    x = x / (1.0 + det_sqrt(1.0 + x * x));
  }
  const double x2 = x * x;
  double p = -1.0 / 19.0;
  p = p * x2 + 1.0 / 17.0;
  p = p * x2 - 1.0 / 15.0;
  p = p * x2 + 1.0 / 13.0;
  p = p * x2 - 1.0 / 11.0;
  p = p * x2 + 1.0 / 9.0;
  p = p * x2 - 1.0 / 7.0;
  p = p * x2 + 1.0 / 5.0;
  p = p * x2 - 1.0 / 3.0;
  return 8.0 * (x + x * x2 * p);
}

constexpr double det_atan(double x) noexcept {
  const double ax = det_abs(x);
  const double r = ax <= 1.0 ? det_atan_unit(ax) : kDetHalfPi - det_atan_unit(1.0 / ax);
  return x < 0 ? -r : r;
}

// Four-quadrant arctangent in (-pi, pi]; (0, 0) gives 0.
constexpr double det_atan2(double y, double x) noexcept {
  if (x == 0 && y == 0) {
    return 0;
  }
  const double ay = det_abs(y), ax = det_abs(x);
  double a = ay <= ax ? det_atan_unit(ay / ax) : kDetHalfPi - det_atan_unit(ax / ay);
  if (x < 0) {
    a = kDetPi - a;
  }
  return y < 0 ? -a : a;
}

constexpr double det_asin(double x) noexcept {
  if (x >= 1) {
    return kDetHalfPi;
  }
  if (x <= -1) {
    return -kDetHalfPi;
  }
  return det_atan2(x, det_sqrt((1.0 - x) * (1.0 + x)));
}

// Wraps to (-pi, pi] with the same bits everywhere (std::remainder is exact too, but this keeps
// the one definition next to the functions that produce the angles).
constexpr double det_wrap_pi(double a) noexcept {
  constexpr double kTwoPi = 2.0 * kDetPi;
  if (a > kDetPi || a <= -kDetPi) {
    const double k = a / kTwoPi;
    const double kr = k < 0 ? -static_cast<double>(static_cast<long long>(-k + 0.5))
                            : static_cast<double>(static_cast<long long>(k + 0.5));
    a -= kr * kTwoPi;
    if (a > kDetPi) {
      a -= kTwoPi;
    } else if (a <= -kDetPi) {
      a += kTwoPi;
    }
  }
  return a;
}

// x^g for x in [0, 1] and g in [0, 16): the integer part by multiplication, the fraction bit by
// bit through repeated square roots (x^(1/2^k)), so only exact IEEE operations are used.
constexpr double det_pow_unit(double x, double g) noexcept {
  if (x <= 0) {
    return 0;
  }
  if (x >= 1) {
    return 1;
  }
  double r = 1.0;
  int whole = static_cast<int>(g);
  double frac = g - whole;
  for (int i = 0; i < whole; ++i) {
    r *= x;
  }
  double root = x;
  for (int k = 0; k < 48 && frac > 0; ++k) {
    root = det_sqrt(root);
    frac *= 2.0;
    if (frac >= 1.0) {
      r *= root;
      frac -= 1.0;
    }
  }
  return r;
}

}  // namespace deckhand::moire
