#include "drivers/ppm/file_emitter.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

namespace deckhand {

namespace {
constexpr char kHeader[] = "frame,edge,t_ns,level\n";
}

std::unique_ptr<FileEmitter> FileEmitter::open(const std::string& path, const PpmTiming& timing,
                                               std::string* error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (error != nullptr) {
      *error = path + ": " + std::strerror(errno);
    }
    return nullptr;
  }
  return std::make_unique<FileEmitter>(fd, timing);
}

FileEmitter::FileEmitter(int fd, const PpmTiming& timing) noexcept : fd_(fd), timing_(timing) {
  if (write_all(kHeader, sizeof kHeader - 1) != 0) {
    ++stats_.errors;
  }
}

FileEmitter::~FileEmitter() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

int FileEmitter::write_all(const char* data, std::size_t len) noexcept {
  while (len > 0) {
    const ssize_t n = ::write(fd_, data, len);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      stats_.last_errno = errno;
      return -errno;
    }
    data += n;
    len -= static_cast<std::size_t>(n);
  }
  return 0;
}

int FileEmitter::emit(const ChannelFrame& frame, std::int64_t frame_start_ns) noexcept {
  make_ppm_edges(frame, timing_, frame_start_ns, edges_);
  char* p = buffer_.data();
  char* const end = buffer_.data() + buffer_.size();
  for (int k = 0; k < edges_.count; ++k) {
    const PpmEdge& e = edges_.edges[static_cast<std::size_t>(k)];
    p = std::to_chars(p, end, stats_.frames).ptr;
    *p++ = ',';
    p = std::to_chars(p, end, k).ptr;
    *p++ = ',';
    p = std::to_chars(p, end, e.t_ns).ptr;
    *p++ = ',';
    *p++ = static_cast<char>('0' + e.level);
    *p++ = '\n';
  }
  const int rc = write_all(buffer_.data(), static_cast<std::size_t>(p - buffer_.data()));
  if (rc != 0) {
    ++stats_.errors;
    return rc;
  }
  ++stats_.frames;
  return 0;
}

}  // namespace deckhand
