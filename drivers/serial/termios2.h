#pragma once
// termios2 access (TCGETS2/TCSETS2 with BOTHER) in its own translation unit: <asm/termbits.h>
// redefines struct termios and cannot share a file with glibc's <termios.h>.
// Reentrant.
#include <cstdint>

namespace deckhand::serial::detail {

// Sets input and output speed to `baud` (any integer rate; the driver picks its nearest divisor;
// a standard rate is stored as its Bxxx code).
// Returns 0 or an errno value.
int set_baud_termios2(int fd, std::uint32_t baud) noexcept;
// Reads the rate the driver actually stored. Returns 0 or an errno value.
int get_baud_termios2(int fd, std::uint32_t& in_baud, std::uint32_t& out_baud) noexcept;

}  // namespace deckhand::serial::detail
