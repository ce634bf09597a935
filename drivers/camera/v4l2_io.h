#pragma once
// The kernel calls the V4L2 driver makes, behind one seam so host unit tests can put a scripted
// device in its place (the host kernel here has no V4L2; the real proof runs in the VM against
// vivid, tests/system/). Results follow the kernel's convention: >= 0 on success, -errno on
// failure, so no caller depends on the thread's errno.
//
// KernelV4l2Io is stateless and thread-safe. Test doubles document their own thread model.
#include <sys/types.h>

#include <cstddef>

namespace deckhand::camera {

class V4l2Io {
 public:
  virtual ~V4l2Io() = default;
  // realpath(3) into out[size]: a /dev/v4l/by-id link names the node it points to now.
  virtual int resolve_path(const char* path, char* out, std::size_t size) noexcept = 0;
  virtual int open(const char* path, int flags) noexcept = 0;
  virtual int close(int fd) noexcept = 0;
  // Retries EINTR, so a signal never looks like a device error.
  virtual int ioctl(int fd, unsigned long request, void* arg) noexcept = 0;
  // Maps the buffer at `offset` of `fd` at exactly `addr` (MAP_FIXED | MAP_SHARED, read and
  // write), replacing whatever reservation is there. Returns 0 or -errno.
  virtual int map_fixed(void* addr, std::size_t length, int fd, off_t offset) noexcept = 0;
  // poll(2) on one descriptor; *revents receives what happened. Returns >0 ready, 0 timeout.
  virtual int poll(int fd, short events, int timeout_ms, short* revents) noexcept = 0;
};

// The real kernel.
V4l2Io& kernel_v4l2_io() noexcept;

}  // namespace deckhand::camera
