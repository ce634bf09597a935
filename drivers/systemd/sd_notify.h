#pragma once
// systemd's notification protocol, implemented here because the binary is static (no
// libsystemd): a datagram "READY=1", "WATCHDOG=1", "STATUS=..." to the AF_UNIX socket named by
// $NOTIFY_SOCKET (a path, or an abstract name when it starts with '@').
//
// Thread-safe after construction (sendto on a datagram socket); non-blocking.
#include <cstdint>
#include <string>
#include <string_view>

namespace deckhand {

class SdNotifier {
 public:
  // Reads $NOTIFY_SOCKET and $WATCHDOG_USEC; inactive (every call a no-op returning true) when
  // not started by systemd with Type=notify.
  SdNotifier();
  explicit SdNotifier(const std::string& socket_path, std::int64_t watchdog_usec = 0);
  SdNotifier(const SdNotifier&) = delete;
  SdNotifier& operator=(const SdNotifier&) = delete;
  ~SdNotifier();

  bool active() const noexcept { return fd_ >= 0; }
  // WatchdogSec= as configured by systemd (0 = no watchdog); ping at least twice per period.
  std::int64_t watchdog_usec() const noexcept { return watchdog_usec_; }

  bool ready() { return send("READY=1"); }
  bool watchdog() { return send("WATCHDOG=1"); }
  bool stopping() { return send("STOPPING=1"); }
  bool reloading() { return send("RELOADING=1"); }
  bool status(std::string_view text);
  // Sends an arbitrary state string (newline-separated assignments). False on failure.
  bool send(std::string_view state);

 private:
  void open_socket(const std::string& path);
  int fd_ = -1;
  std::string path_;
  std::int64_t watchdog_usec_ = 0;
};

}  // namespace deckhand
