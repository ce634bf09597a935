#pragma once
#include <cstdint>

namespace deckhand {

// Nanoseconds of CLOCK_MONOTONIC (SPEC §1). Thread-safe.
std::int64_t monotonic_ns() noexcept;

inline constexpr std::int64_t kNsPerUs = 1'000;
inline constexpr std::int64_t kNsPerMs = 1'000'000;
inline constexpr std::int64_t kNsPerS = 1'000'000'000;

}  // namespace deckhand
