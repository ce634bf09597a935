#include "vision/moire/fixed_point.h"

#include <algorithm>
#include <cmath>

namespace deckhand::moire {

double det_sqrt_runtime(double x) noexcept {
  return x > 0 ? std::sqrt(x) : 0.0;  // IEEE sqrt is correctly rounded on every target
}

constinit const TwiddleTable kTwiddles = make_twiddle_table();

namespace {

constexpr int kCordicSteps = 32;

// atan(2^-i) with 2^34 = π (three guard bits over the result's 2^31 = π), rounded.
constexpr int kGuardBits = 3;
constexpr std::array<std::int64_t, kCordicSteps> make_cordic_table() {
  std::array<std::int64_t, kCordicSteps> t{};
  double p = 1.0;
  for (int i = 0; i < kCordicSteps; ++i) {
    const double units = det_atan(p) * (17179869184.0 / kDetPi);
    t[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(units + 0.5);
    p *= 0.5;
  }
  return t;
}
constexpr std::array<std::int64_t, kCordicSteps> kCordicAtan = make_cordic_table();
static_assert(kCordicAtan[0] == (std::int64_t{536870912} << kGuardBits), "atan(1) = π/4");

}  // namespace

int significant_bits(std::int64_t v) noexcept {
  std::uint64_t u =
      v < 0 ? static_cast<std::uint64_t>(-(v + 1)) + 1u : static_cast<std::uint64_t>(v);
  int bits = 0;
  while (u != 0) {
    u >>= 1;
    ++bits;
  }
  return bits;
}

std::int32_t cordic_atan2_turns(std::int64_t y, std::int64_t x) noexcept {
  if (x == 0 && y == 0) {
    return 0;
  }
  // Normalise to 52 bits: the integers then carry more direction than the 32 micro-rotations
  // resolve, and the CORDIC gain (1.647) still leaves int64 headroom.
  const int bits = std::max(significant_bits(x), significant_bits(y));
  if (bits > 52) {
    x >>= (bits - 52);  // arithmetic shift: the quadrant is kept
    y >>= (bits - 52);
  } else if (bits < 52) {
    x *= std::int64_t{1} << (52 - bits);
    y *= std::int64_t{1} << (52 - bits);
  }
  // Rotate into the right half-plane.
  std::int64_t angle = 0;
  if (x < 0) {
    x = -x;
    y = -y;
    angle = std::int64_t{1} << (31 + kGuardBits);  // half a turn
  }
  for (int i = 0; i < kCordicSteps; ++i) {
    const std::int64_t xs = x >> i, ys = y >> i;
    if (y > 0) {
      x += ys;
      y -= xs;
      angle += kCordicAtan[static_cast<std::size_t>(i)];
    } else {
      x -= ys;
      y += xs;
      angle -= kCordicAtan[static_cast<std::size_t>(i)];
    }
  }
  const std::int64_t rounded = (angle + (std::int64_t{1} << (kGuardBits - 1))) >> kGuardBits;
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(rounded)));
}

}  // namespace deckhand::moire
