#include "vision/moire/fixed_point.h"

#include <algorithm>
#include <cmath>

namespace deckhand::moire {

double det_sqrt_runtime(double x) noexcept {
  return x > 0 ? std::sqrt(x) : 0.0;  // IEEE sqrt is correctly rounded on every target
}

constinit const TwiddleTable kTwiddles = make_twiddle_table();

namespace {

constexpr int kCordicSteps = 30;

// atan(2^-i) in signed turns (2^31 = π), rounded.
constexpr std::array<std::int32_t, kCordicSteps> make_cordic_table() {
  std::array<std::int32_t, kCordicSteps> t{};
  double p = 1.0;
  for (int i = 0; i < kCordicSteps; ++i) {
    const double turns = det_atan(p) * (2147483648.0 / kDetPi);
    t[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(turns + 0.5);
    p *= 0.5;
  }
  return t;
}
constexpr std::array<std::int32_t, kCordicSteps> kCordicAtan = make_cordic_table();
static_assert(kCordicAtan[0] == 536870912, "atan(1) is an eighth of a turn");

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
  // Scale so |x|, |y| < 2^29: the CORDIC gain (1.647) then stays inside 31 bits.
  const int bits = std::max(significant_bits(x), significant_bits(y));
  if (bits > 29) {
    x >>= (bits - 29);  // arithmetic shift: the quadrant is kept
    y >>= (bits - 29);
  } else if (bits < 24) {
    x *= std::int64_t{1} << (24 - bits);  // small inputs keep 24 bits of direction
    y *= std::int64_t{1} << (24 - bits);
  }
  // Rotate into the right half-plane.
  std::int64_t angle = 0;
  if (x < 0) {
    x = -x;
    y = -y;
    angle = std::int64_t{1} << 31;  // half a turn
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
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(angle)));
}

}  // namespace deckhand::moire
