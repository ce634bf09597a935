#pragma once
// A MAVLink transport as the companion link sees it: bytes in, whole frames out. One file pair
// per transport in drivers/mavlink/ (UDP, TCP client, serial); tests use a socketpair.
//
// Thread-bound to the link's thread. read() is its wait point; neither call allocates.
#include <cstddef>
#include <cstdint>
#include <span>

namespace deckhand::companion {

class ByteLink {
 public:
  virtual ~ByteLink() = default;
  // (Re)opens the transport; false when it cannot now (peer absent, device missing): the caller
  // retries later. Must not block for long (a TCP connect waits at most ~1 s).
  virtual bool open() noexcept = 0;
  virtual void close() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
  // Waits at most `timeout_ms` for bytes: the count read, 0 when none came, −1 when the
  // transport failed (peer closed, device gone; it is closed then).
  virtual long read(std::span<std::uint8_t> out, int timeout_ms) noexcept = 0;
  // One whole frame or nothing (a full buffer drops it); false when it was not sent.
  virtual bool write(std::span<const std::uint8_t> frame) noexcept = 0;
  virtual const char* name() const noexcept = 0;
};

}  // namespace deckhand::companion
