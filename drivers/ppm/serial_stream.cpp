#include "drivers/ppm/serial_stream.h"

#include <cerrno>
#include <cstring>

#include "core/clock.h"

namespace deckhand {

std::unique_ptr<SerialStream> SerialStream::open(const std::string& path,
                                                 const serial::SerialSettings& settings,
                                                 std::string* error) {
  auto s = std::make_unique<SerialStream>(path, settings);
  if (s->link_.service(monotonic_ns()) != serial::LinkState::kConnected) {
    if (error != nullptr) {
      const serial::LinkStats& st = s->link_.stats();
      *error = path + ": " + serial::to_string(st.last_error) +
               (st.last_errno != 0 ? std::string(" (") + std::strerror(st.last_errno) + ")" : "");
    }
    return nullptr;
  }
  return s;
}

SerialStream::SerialStream(std::string path, const serial::SerialSettings& settings)
    : link_(std::move(path), settings) {}

ssize_t SerialStream::result(const serial::IoResult& r) noexcept {
  switch (r.status) {
    case serial::SerialStatus::kOk:
    case serial::SerialStatus::kTimeout: return static_cast<ssize_t>(r.bytes);
    case serial::SerialStatus::kNotOpen:
    case serial::SerialStatus::kDisconnected:
      return r.bytes > 0 ? static_cast<ssize_t>(r.bytes) : -ENOTCONN;
    default: return -(r.sys_errno != 0 ? r.sys_errno : EIO);
  }
}

ssize_t SerialStream::write_some(std::span<const std::uint8_t> bytes) noexcept {
  const std::int64_t now = monotonic_ns();
  link_.service(now);
  return result(link_.write(bytes, 0, now));
}

ssize_t SerialStream::read_some(std::span<std::uint8_t> bytes) noexcept {
  const std::int64_t now = monotonic_ns();
  link_.service(now);
  return result(link_.read(bytes, 0, now));
}

}  // namespace deckhand
