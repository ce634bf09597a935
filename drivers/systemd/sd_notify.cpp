#include "drivers/systemd/sd_notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace deckhand {

SdNotifier::SdNotifier() {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || path[0] == '\0') {
    return;
  }
  if (const char* wd = std::getenv("WATCHDOG_USEC")) {
    // Honour WATCHDOG_PID: the watchdog is ours only if it names this process (or is absent).
    const char* pid = std::getenv("WATCHDOG_PID");
    if (pid == nullptr || std::atol(pid) == static_cast<long>(getpid())) {
      watchdog_usec_ = std::atoll(wd);
    }
  }
  open_socket(path);
}

SdNotifier::SdNotifier(const std::string& socket_path, std::int64_t watchdog_usec)
    : watchdog_usec_(watchdog_usec) {
  open_socket(socket_path);
}

SdNotifier::~SdNotifier() {
  if (fd_ >= 0) {
    close(fd_);
  }
}

void SdNotifier::open_socket(const std::string& path) {
  if (path.empty() || path.size() >= sizeof(sockaddr_un::sun_path)) {
    return;
  }
  if (path[0] != '/' && path[0] != '@') {
    return;  // systemd only uses absolute paths or abstract names
  }
  fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  path_ = path;
}

bool SdNotifier::status(std::string_view text) {
  std::string s("STATUS=");
  s.append(text);
  return send(s);
}

bool SdNotifier::send(std::string_view state) {
  if (fd_ < 0) {
    return true;
  }
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path_.data(), path_.size());
  socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path_.size());
  if (path_[0] == '@') {
    addr.sun_path[0] = '\0';  // abstract namespace: no terminating NUL is part of the name
  } else {
    ++len;  // include the NUL of a filesystem path
  }
  const ssize_t n = sendto(fd_, state.data(), state.size(), MSG_NOSIGNAL,
                           reinterpret_cast<const sockaddr*>(&addr), len);
  return n == static_cast<ssize_t>(state.size());
}

}  // namespace deckhand
