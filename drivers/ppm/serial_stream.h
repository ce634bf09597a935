#pragma once
// A ByteStream over the serial layer's SerialLink (drivers/serial): raw, exclusive,
// non-blocking, any baud through termios2, and reconnect with back-off after an unplug. Every
// call is non-blocking (timeout 0) so the PPM thread keeps its rhythm; generation() tells the
// emitter a new connection needs its start-up again (the encoder resets when its USB port
// reopens). Thread-bound to the PPM thread.
#include <memory>
#include <string>

#include "drivers/ppm/byte_stream.h"
#include "drivers/serial/serial_link.h"

namespace deckhand {

class SerialStream final : public ByteStream {
 public:
  // Opens `path` now; nullptr with `error` ("PATH: reason") when the first open fails.
  static std::unique_ptr<SerialStream> open(const std::string& path,
                                            const serial::SerialSettings& settings,
                                            std::string* error);
  SerialStream(std::string path, const serial::SerialSettings& settings);

  ssize_t write_some(std::span<const std::uint8_t> bytes) noexcept override;
  ssize_t read_some(std::span<std::uint8_t> bytes) noexcept override;
  std::uint64_t generation() const noexcept override { return link_.generation(); }
  serial::SerialLink& link() noexcept { return link_; }

 private:
  static ssize_t result(const serial::IoResult& r) noexcept;
  serial::SerialLink link_;
};

}  // namespace deckhand
