#pragma once
// Bad replay input: one line naming the file and the line or byte offset (SPEC §7: "non-zero
// with a one-line reason on bad input"). Readers return the good prefix of what they read plus
// at most one InputError, so nothing valid before the fault is lost. Value type; reentrant.
#include <cstdint>
#include <optional>
#include <string>

namespace deckhand::replay {

struct InputError {
  std::string file;
  std::int64_t line = 0;          // 1-based; 0 when the error has no line
  std::int64_t byte_offset = -1;  // when the error is at a byte position
  std::string message;

  // "FILE:LINE: message", "FILE: byte offset N: message" or "FILE: message".
  std::string text() const;
};

}  // namespace deckhand::replay
