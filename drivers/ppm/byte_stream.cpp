#include "drivers/ppm/byte_stream.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace deckhand {

FdStream::FdStream(int fd) noexcept : fd_(fd) {
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) {
    ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
  }
}

FdStream::~FdStream() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

ssize_t FdStream::write_some(std::span<const std::uint8_t> bytes) noexcept {
  for (;;) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n >= 0) {
      return n;
    }
    if (errno == EINTR) {
      continue;
    }
    return errno == EAGAIN ? 0 : -errno;
  }
}

ssize_t FdStream::read_some(std::span<std::uint8_t> bytes) noexcept {
  for (;;) {
    const ssize_t n = ::read(fd_, bytes.data(), bytes.size());
    if (n >= 0) {
      return n;
    }
    if (errno == EINTR) {
      continue;
    }
    return errno == EAGAIN ? 0 : -errno;
  }
}

}  // namespace deckhand
