#include "render/det_math.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace deckhand::render::det {
namespace {

// ln 2 split so that k·kLn2Hi is exact for |k| < 2^20 (fdlibm's constants).
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;
constexpr double kLog2e = 1.44269504088896338700e+00;
// π/2 in three parts of 33 bits each (fdlibm), for Cody–Waite reduction.
constexpr double kPio2_1 = 1.57079632673412561417e+00;
constexpr double kPio2_2 = 6.07710050630396597660e-11;
constexpr double kPio2_3 = 2.02226624871116645580e-21;
constexpr double kTwoOverPi = 6.36619772367581382433e-01;

// Taylor series to degree 17/16 on |r| <= π/4: truncation below 1e-19.
double sin_kernel(double r) noexcept {
  const double z = r * r;
  double p = 1.0 / 355687428096000.0;  // 1/17!
  p = p * z - 1.0 / 1307674368000.0;   // 1/15!
  p = p * z + 1.0 / 6227020800.0;      // 1/13!
  p = p * z - 1.0 / 39916800.0;        // 1/11!
  p = p * z + 1.0 / 362880.0;          // 1/9!
  p = p * z - 1.0 / 5040.0;            // 1/7!
  p = p * z + 1.0 / 120.0;             // 1/5!
  p = p * z - 1.0 / 6.0;               // 1/3!
  return r + r * z * p;
}

double cos_kernel(double r) noexcept {
  const double z = r * r;
  double p = -1.0 / 6402373705728000.0;  // -1/18!
  p = p * z + 1.0 / 20922789888000.0;    // 1/16!
  p = p * z - 1.0 / 87178291200.0;       // 1/14!
  p = p * z + 1.0 / 479001600.0;         // 1/12!
  p = p * z - 1.0 / 3628800.0;           // 1/10!
  p = p * z + 1.0 / 40320.0;             // 1/8!
  p = p * z - 1.0 / 720.0;               // 1/6!
  p = p * z + 1.0 / 24.0;                // 1/4!
  // 1 - z/2 + z²·p, arranged so the large terms are added last.
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + z * z * p);
}

// Returns the quadrant (k mod 4) and the reduced argument r = x - k·π/2, |r| <= ~π/4.
int reduce(double x, double& r) noexcept {
  const double k = floor_fast(x * kTwoOverPi + 0.5);
  r = ((x - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
  const long long ki = static_cast<long long>(k);
  return static_cast<int>(ki & 3);
}

}  // namespace

double exp(double x) noexcept {
  if (std::isnan(x)) {
    return x;
  }
  if (x > 709.782712893384) {
    return std::numeric_limits<double>::infinity();
  }
  if (x < -745.1332191019412) {
    return 0.0;
  }
  const double k = floor_fast(x * kLog2e + 0.5);
  const double r_hi = x - k * kLn2Hi;
  const double r_lo = k * kLn2Lo;
  const double r = r_hi - r_lo;
  // e^r on |r| <= 0.347 by Taylor to degree 13 (truncation < 5e-18), Horner.
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  // 1 + r + r²·p with the small part summed first.
  const double e = 1.0 + (r_hi + (r * r * p - r_lo));
  const int ki = static_cast<int>(k);
  if (ki > -1022 && ki < 1023) {
    // 2^k built from its bits: exact, and without libm's scalbn call.
    const std::uint64_t bits = static_cast<std::uint64_t>(ki + 1023) << 52;
    return e * std::bit_cast<double>(bits);
  }
  return std::ldexp(e, ki);
}

double log(double x) noexcept {
  if (std::isnan(x) || x < 0.0) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (x == 0.0) {
    return -std::numeric_limits<double>::infinity();
  }
  if (std::isinf(x)) {
    return x;
  }
  int e = 0;
  double m = std::frexp(x, &e);  // x = m·2^e, m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    e -= 1;
  }
  // log m = 2·atanh(s), s = (m-1)/(m+1), |s| <= 0.1716; series to s^23 (truncation < 1e-18).
  const double f = m - 1.0;
  const double s = f / (2.0 + f);
  const double z = s * s;
  double p = 1.0 / 23.0;
  p = p * z + 1.0 / 21.0;
  p = p * z + 1.0 / 19.0;
  p = p * z + 1.0 / 17.0;
  p = p * z + 1.0 / 15.0;
  p = p * z + 1.0 / 13.0;
  p = p * z + 1.0 / 11.0;
  p = p * z + 1.0 / 9.0;
  p = p * z + 1.0 / 7.0;
  p = p * z + 1.0 / 5.0;
  p = p * z + 1.0 / 3.0;
  // fdlibm's arrangement: log(1+f) = f - f²/2 + s·(f²/2 + R) keeps the error near 1 ulp.
  const double hfsq = 0.5 * f * f;
  const double R = z * p * 2.0;  // 2·(z/3 + z²/5 + ...)
  const double log_m = f - (hfsq - s * (hfsq + R));
  const double de = static_cast<double>(e);
  return de * kLn2Hi + (de * kLn2Lo + log_m);
}

double pow(double x, double y) noexcept {
  if (y == 0.0) {
    return 1.0;
  }
  if (x == 0.0) {
    return y > 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  }
  if (x == 1.0) {
    return 1.0;
  }
  return exp(y * log(x));
}

double sin(double x) noexcept {
  double r = 0;
  switch (reduce(x, r)) {
    case 0: return sin_kernel(r);
    case 1: return cos_kernel(r);
    case 2: return -sin_kernel(r);
    default: return -cos_kernel(r);
  }
}

double cos(double x) noexcept {
  double r = 0;
  switch (reduce(x, r)) {
    case 0: return cos_kernel(r);
    case 1: return -sin_kernel(r);
    case 2: return -cos_kernel(r);
    default: return sin_kernel(r);
  }
}

void sincos_pi(double x, double& s, double& c) noexcept {
  const double k = floor_fast(x + 0.5);
  double r = x - k;  // exact; in [-1/2, 1/2)
  const bool odd = (static_cast<long long>(k) & 1) != 0;
  // Fold |r| into [0, 1/4] so the kernels run on |πr| <= π/4.
  const bool neg = r < 0;
  if (neg) {
    r = -r;
  }
  double sv = 0, cv = 0;
  if (r <= 0.25) {
    const double a = r * 3.14159265358979323846;
    sv = sin_kernel(a);
    cv = cos_kernel(a);
  } else {
    const double a = (0.5 - r) * 3.14159265358979323846;  // 0.5 − r is exact
    sv = cos_kernel(a);
    cv = sin_kernel(a);
  }
  if (neg) {
    sv = -sv;
  }
  if (odd) {
    sv = -sv;
    cv = -cv;
  }
  s = sv;
  c = cv;
}

}  // namespace deckhand::render::det
