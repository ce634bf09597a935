#include "drivers/camera/v4l2_io.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

namespace deckhand::camera {
namespace {

class KernelV4l2Io final : public V4l2Io {
 public:
  int resolve_path(const char* path, char* out, std::size_t size) noexcept override {
    char resolved[PATH_MAX];
    if (::realpath(path, resolved) == nullptr) {
      return -errno;
    }
    const std::size_t n = std::strlen(resolved);
    if (n + 1 > size) {
      return -ENAMETOOLONG;
    }
    std::memcpy(out, resolved, n + 1);
    return 0;
  }
  int open(const char* path, int flags) noexcept override {
    const int fd = ::open(path, flags);
    return fd >= 0 ? fd : -errno;
  }
  int close(int fd) noexcept override { return ::close(fd) == 0 ? 0 : -errno; }
  int ioctl(int fd, unsigned long request, void* arg) noexcept override {
    int r;
    do {
      r = ::ioctl(fd, request, arg);
    } while (r < 0 && errno == EINTR);
    return r >= 0 ? r : -errno;
  }
  int map_fixed(void* addr, std::size_t length, int fd, off_t offset) noexcept override {
    void* p = ::mmap(addr, length, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_FIXED, fd, offset);
    return p == MAP_FAILED ? -errno : 0;
  }
  int poll(int fd, short events, int timeout_ms, short* revents) noexcept override {
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    *revents = p.revents;
    return r >= 0 ? r : -errno;
  }
};

}  // namespace

V4l2Io& kernel_v4l2_io() noexcept {
  static KernelV4l2Io io;
  return io;
}

}  // namespace deckhand::camera
