#pragma once
// One open serial port: raw mode, any baud rate, exclusive, non-blocking.
//
// open() puts the tty in raw mode (no echo, no line discipline, no CR/LF mapping, no flow
// control unless asked), sets the rate through termios2/BOTHER (so 100000 for SBUS works like
// 115200) and reads it back, sets parity and stop bits, and takes the port exclusively twice
// over: TIOCEXCL (binds unprivileged openers only; root ignores it) and flock(LOCK_EX), which
// binds everyone who also locks, as pyserial's exclusive mode and minicom do.
//
// Reads and writes never block past their deadline: the descriptor is O_NONBLOCK and every wait
// is a poll() with a timeout. A hang-up (USB unplug, pty master closed) comes back as
// SerialStatus::kDisconnected; SerialLink turns that into a reconnect with back-off.
//
// Thread model: thread-bound to the thread that owns the device (the IMU thread, the PPM
// thread...). Not copyable (it owns a descriptor); movable.
#include <cstdint>
#include <span>
#include <string>

#include "drivers/serial/serial_status.h"

namespace deckhand::serial {

enum class Parity : std::uint8_t { kNone, kEven, kOdd };

struct SerialSettings {
  std::uint32_t baud = 115200;
  int data_bits = 8;  // 5..8
  Parity parity = Parity::kNone;
  int stop_bits = 1;  // 1 or 2
  bool hardware_flow_control = false;
  bool exclusive = true;

  // SBUS: 100000 baud, 8E2 (the line inversion is the hardware's job).
  static SerialSettings sbus() { return {100000, 8, Parity::kEven, 2, false, true}; }
  // Bits on the wire per character, start bit included (for timing estimates).
  int bits_per_char() const noexcept {
    return 1 + data_bits + (parity == Parity::kNone ? 0 : 1) + stop_bits;
  }
  // Nanoseconds one character takes on the wire.
  std::int64_t char_time_ns() const noexcept {
    return baud == 0 ? 0 : static_cast<std::int64_t>(bits_per_char()) * 1'000'000'000 / baud;
  }
};

class SerialPort {
 public:
  SerialPort() noexcept = default;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  ~SerialPort() { close(); }

  // Opens and configures `path`. On failure the port stays closed and errno_value() says why.
  SerialStatus open(const char* path, const SerialSettings& settings) noexcept;
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  int fd() const noexcept { return fd_; }
  int errno_value() const noexcept { return last_errno_; }
  // The rate the driver stored, read back after open (termios2 c_ospeed).
  std::uint32_t actual_baud() const noexcept { return actual_baud_; }
  const SerialSettings& settings() const noexcept { return settings_; }
  // What the driver kept, read back after open: data bits, parity and stop bits as stored in
  // c_cflag, the rate from termios2. A pty, for one, forces 8N (see docs/links.md).
  const SerialSettings& effective_settings() const noexcept { return effective_; }

  // Waits up to timeout_ms for input and reads what is there (at most buf.size() bytes).
  // kOk with bytes > 0, kTimeout with bytes == 0, or kDisconnected.
  IoResult read(std::span<std::uint8_t> buf, int timeout_ms) noexcept;
  // Writes all of `data`, waiting for room up to timeout_ms in total. kTimeout reports how many
  // bytes went before the deadline.
  IoResult write(std::span<const std::uint8_t> data, int timeout_ms) noexcept;
  // Discards unread input (after stopping a streaming device).
  void discard_input() noexcept;
  // Waits until the output has been transmitted (tcdrain). Blocking; start-up only.
  SerialStatus drain_output() noexcept;

 private:
  SerialStatus configure() noexcept;
  int fd_ = -1;
  int last_errno_ = 0;
  std::uint32_t actual_baud_ = 0;
  SerialSettings settings_;
  SerialSettings effective_;
};

}  // namespace deckhand::serial
