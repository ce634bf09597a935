#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

#include "drivers/systemd/sd_notify.h"

namespace deckhand {
namespace {

// Plays systemd's side: a datagram socket bound where $NOTIFY_SOCKET points.
class FakeSystemd {
 public:
  explicit FakeSystemd(const std::string& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    socklen_t len;
    if (path[0] == '@') {
      std::memcpy(a.sun_path + 1, path.data() + 1, path.size() - 1);
      len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size());
    } else {
      unlink(path.c_str());
      std::memcpy(a.sun_path, path.data(), path.size());
      len = sizeof a;
    }
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&a), len), 0);
  }
  ~FakeSystemd() {
    close(fd_);
    if (path_[0] == '/') {
      unlink(path_.c_str());
    }
  }
  std::string receive() {
    char buf[256];
    timeval tv{2, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string path_;
  int fd_;
};

TEST(SdNotify, SendsReadyWatchdogAndStatusToAPathSocket) {
  const std::string path = "/tmp/deckhand-notify-" + std::to_string(getpid());
  FakeSystemd systemd(path);
  SdNotifier n(path, 2'000'000);
  ASSERT_TRUE(n.active());
  EXPECT_TRUE(n.ready());
  EXPECT_EQ(systemd.receive(), "READY=1");
  EXPECT_TRUE(n.watchdog());
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
  EXPECT_TRUE(n.status("hover, moire ok"));
  EXPECT_EQ(systemd.receive(), "STATUS=hover, moire ok");
  EXPECT_EQ(n.watchdog_usec(), 2'000'000);
}

TEST(SdNotify, AbstractNamespaceSocket) {
  const std::string name = "@deckhand-notify-abstract-" + std::to_string(getpid());
  FakeSystemd systemd(name);
  SdNotifier n(name);
  EXPECT_TRUE(n.stopping());
  EXPECT_EQ(systemd.receive(), "STOPPING=1");
}

TEST(SdNotify, InactiveWithoutNotifySocket) {
  unsetenv("NOTIFY_SOCKET");
  SdNotifier n;
  EXPECT_FALSE(n.active());
  EXPECT_TRUE(n.ready());  // a no-op, not an error, outside systemd
}

TEST(SdNotify, ReadsEnvironmentLikeSystemdSetsIt) {
  const std::string path = "/tmp/deckhand-notify-env-" + std::to_string(getpid());
  FakeSystemd systemd(path);
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  setenv("WATCHDOG_USEC", "5000000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  SdNotifier n;
  EXPECT_TRUE(n.active());
  EXPECT_EQ(n.watchdog_usec(), 5'000'000);
  setenv("WATCHDOG_PID", "1", 1);  // someone else's watchdog
  SdNotifier other;
  EXPECT_EQ(other.watchdog_usec(), 0);
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
}

}  // namespace
}  // namespace deckhand
