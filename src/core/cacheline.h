#pragma once
// One constant for cache-line separation. GCC 12 reports
// std::hardware_destructive_interference_size as 64 on x86 but 256 on aarch64 (and warns that it
// is ABI-unstable); 128 covers the adjacent-line prefetcher on x86 and the 128-byte lines of
// Apple/Neoverse-class ARM without the 256-byte waste.
#include <cstddef>

namespace deckhand {
inline constexpr std::size_t kCacheLine = 128;
}  // namespace deckhand
