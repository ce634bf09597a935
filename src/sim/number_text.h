#pragma once
// Numbers written for people (CLI vocabulary, docs/conventions.md): the shortest text that
// reads back as the same double (std::to_chars without a precision), and the same after
// rounding to a number of significant digits, for figures whose last bits are arithmetic noise
// (0.03 m × 100 is 3.0000000000000004 cm). JSON gets `null` for what never happened.
// Free functions; reentrant.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace deckhand::sim {

inline std::string shortest(double v) {
  if (!std::isfinite(v)) {
    return "null";
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Rounded to `digits` significant digits first (1 … 17).
inline std::string shortest_sig(double v, int digits) {
  if (!std::isfinite(v)) {
    return "null";
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
  return shortest(std::strtod(buf, nullptr));
}

}  // namespace deckhand::sim
