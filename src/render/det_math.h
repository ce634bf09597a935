#pragma once
// Deterministic elementary functions for everything that reaches the renderer's output.
//
// glibc picks different implementations of exp/log/sin/cos/pow per architecture (x86-64 even
// per CPU, through FMA ifuncs), and their last bits differ. A last-bit difference in a ray or a
// noise sample can flip a quantised pixel, so the renderer's output would stop being
// bit-identical across the flavours. These versions use only +, −, ×, ÷, sqrt, floor and
// ldexp (all exactly rounded by IEEE 754 and compiled with -ffp-contract=off), so they give the
// same bits on x86-64, i686 (SSE2), armhf and aarch64. Accuracy: a few ulp over the ranges the
// renderer uses (tests/unit/render/test_det_math.cpp checks them against libm).
//
// Reentrant (pure functions).

namespace deckhand::render::det {

// floor() without the libm call the x86-64 baseline ISA makes of std::floor (no SSE4.1 roundsd):
// exact for |x| < 2^62, the range of every coordinate the renderer floors.
inline double floor_fast(double x) noexcept {
  const double t = static_cast<double>(static_cast<long long>(x));
  return t > x ? t - 1.0 : t;
}

// e^x. Returns +inf above ~709.78 and 0 below ~-745.
double exp(double x) noexcept;
// Natural logarithm for x > 0 (NaN for x < 0, -inf for 0).
double log(double x) noexcept;
// x^y for x > 0 (exp(y·log x) with an extra-precision log); pow(0, y > 0) = 0.
double pow(double x, double y) noexcept;
// sin and cos with Cody–Waite reduction by π/2; accurate for |x| < 1e5 (angles, not more).
double sin(double x) noexcept;
double cos(double x) noexcept;
// sin(πx) and cos(πx) for any x with exact reduction (x − round(x) is exact in binary floating
// point), for periodic patterns given in periods. Faster than sin/cos.
void sincos_pi(double x, double& s, double& c) noexcept;

}  // namespace deckhand::render::det
