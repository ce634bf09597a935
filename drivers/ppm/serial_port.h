#pragma once
// Opens a serial device raw, exclusive and non-blocking at any baud (termios2 / BOTHER, so
// SBUS's 100000 works). Kept minimal for the PPM links; the general serial layer with
// reconnect lives in drivers/serial. Reentrant.
#include <memory>
#include <string>

#include "drivers/ppm/byte_stream.h"

namespace deckhand {

enum class Parity { kNone, kEven, kOdd };

struct SerialSettings {
  unsigned baud = 115200;
  Parity parity = Parity::kNone;
  int stop_bits = 1;
};

// nullptr with `error` ("PATH: reason") on failure.
std::unique_ptr<FdStream> open_serial_port(const std::string& path, const SerialSettings& s,
                                           std::string* error);
// Applies the settings to an open terminal fd (also used on pty slaves in tests); 0 or -errno.
int configure_serial_fd(int fd, const SerialSettings& s) noexcept;
// Reads back the line settings (for tests and diagnostics); 0 or -errno.
int read_serial_settings(int fd, SerialSettings& out) noexcept;

}  // namespace deckhand
