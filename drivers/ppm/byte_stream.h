#pragma once
// A non-blocking byte pipe to a device: the serial port (SerialStream), or a pipe, socket or
// pty (FdStream). The serial emitters write through this interface, so tests drive them with
// socket pairs, ptys and the simulated AVR's UART.
//
// Thread-bound: one thread writes and reads. Copy disabled (owns a file descriptor).
#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace deckhand {

class ByteStream {
 public:
  virtual ~ByteStream() = default;
  // Both return the bytes moved (possibly fewer than asked, 0 when the device would block) or
  // -errno. Never block.
  virtual ssize_t write_some(std::span<const std::uint8_t> bytes) noexcept = 0;
  virtual ssize_t read_some(std::span<std::uint8_t> bytes) noexcept = 0;
  // Counts (re)connections, for streams that reconnect: when it changes, the device behind
  // may have restarted and needs its start-up again.
  virtual std::uint64_t generation() const noexcept { return 0; }
};

class FdStream final : public ByteStream {
 public:
  // Takes ownership of `fd` and makes it non-blocking.
  explicit FdStream(int fd) noexcept;
  FdStream(const FdStream&) = delete;
  FdStream& operator=(const FdStream&) = delete;
  ~FdStream() override;
  ssize_t write_some(std::span<const std::uint8_t> bytes) noexcept override;
  ssize_t read_some(std::span<std::uint8_t> bytes) noexcept override;
  int fd() const noexcept { return fd_; }

 private:
  int fd_;
};

}  // namespace deckhand
