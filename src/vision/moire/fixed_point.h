#pragma once
// Fixed-point phase arithmetic for the moiré DFT stage.
//
// Phases are unsigned 32-bit "turns" (2^32 = one turn = 2π): addition wraps exactly like the
// angle, so the reference oscillator is a plain integer accumulator. Twiddles come from a Q15
// cosine table indexed by the top 12 bits (rounded), built at compile time with the
// deterministic cosine, so every build holds the same table. The arctangent is a CORDIC in
// vectoring mode on integers (32 micro-rotations, ~1e-9 rad resolution).
//
// Free functions and constant tables; reentrant.
#include <array>
#include <cstdint>

#include "vision/moire/det_math.h"

namespace deckhand::moire {

using Turns = std::uint32_t;  // 2^32 = 2π

inline constexpr double kTurnsPerRad = 4294967296.0 / (2.0 * kDetPi);
inline constexpr double kRadPerTurn = (2.0 * kDetPi) / 4294967296.0;

// Nearest phase in turns; any finite angle (wraps).
constexpr Turns turns_from_rad(double rad) noexcept {
  const double t = rad * (1.0 / (2.0 * kDetPi));
  const double frac = t - static_cast<double>(static_cast<long long>(t));  // (-1, 1)
  const double scaled = (frac < 0 ? frac + 1.0 : frac) * 4294967296.0 + 0.5;
  return static_cast<Turns>(static_cast<std::uint64_t>(scaled));
}
// Signed interpretation in (-π, π].
constexpr double rad_from_turns(Turns t) noexcept {
  return static_cast<double>(static_cast<std::int32_t>(t)) * kRadPerTurn;
}

inline constexpr int kTwiddleBits = 12;
inline constexpr int kTwiddleSize = 1 << kTwiddleBits;
inline constexpr int kQ15One = 32767;

struct TwiddleTable {
  std::array<std::int16_t, kTwiddleSize> cos_q15{};
};

constexpr TwiddleTable make_twiddle_table() {
  TwiddleTable t;
  for (int i = 0; i < kTwiddleSize; ++i) {
    const double c = det_cos(2.0 * kDetPi * static_cast<double>(i) / kTwiddleSize) * kQ15One;
    t.cos_q15[static_cast<std::size_t>(i)] =
        static_cast<std::int16_t>(c < 0 ? -static_cast<int>(-c + 0.5) : static_cast<int>(c + 0.5));
  }
  return t;
}

extern const TwiddleTable kTwiddles;

inline std::int32_t cos_q15(Turns phase) noexcept {
  // Round to the nearest table entry so the quantisation error has zero mean.
  const std::uint32_t index = (phase + (1u << (31 - kTwiddleBits))) >> (32 - kTwiddleBits);
  return kTwiddles.cos_q15[index];
}
inline std::int32_t sin_q15(Turns phase) noexcept {
  return cos_q15(phase - 0x40000000u);
}

// atan2(y, x) in turns (signed: 2^31 = π). (0, 0) gives 0. Inputs of any magnitude.
std::int32_t cordic_atan2_turns(std::int64_t y, std::int64_t x) noexcept;

// Number of significant bits of |v| (0 for 0).
int significant_bits(std::int64_t v) noexcept;

}  // namespace deckhand::moire
