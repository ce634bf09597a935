#pragma once
// A pseudo-terminal pair for tests that need a serial device without hardware: the slave side
// is a real tty (termios, TIOCEXCL, hang-up on master close), the master side plays the device.
// Test-only; thread-bound to the test, except that master_fd() may be used by one emulator
// thread while the test thread uses the slave path.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace deckhand::testing {

class PtyPair {
 public:
  PtyPair() {
    int master = -1;
    int slave = -1;
    if (::openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) {
      throw std::runtime_error("openpty failed");
    }
    master_ = master;
    slave_name_ = ::ttyname(slave);
    // Raw on the master's side too, so bytes pass untouched in both directions before the
    // port under test configures the slave.
    termios t{};
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    // Keeping one slave descriptor open until the code under test opens its own avoids EIO on
    // the master in between; the test closes it with release_slave().
    slave_keep_ = slave;
  }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;
  ~PtyPair() {
    release_slave();
    close_master();
  }

  const std::string& slave_path() const { return slave_name_; }
  int master_fd() const { return master_; }
  void release_slave() {
    if (slave_keep_ >= 0) {
      ::close(slave_keep_);
      slave_keep_ = -1;
    }
  }
  // "Unplugs" the device: the slave sees a hang-up.
  void close_master() {
    if (master_ >= 0) {
      ::close(master_);
      master_ = -1;
    }
  }

  void write_all(std::span<const std::uint8_t> data) const {
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = ::write(master_, data.data() + done, data.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
      } else if (n < 0 && errno != EAGAIN && errno != EINTR) {
        throw std::runtime_error("pty master write failed");
      } else {
        pollfd p{master_, POLLOUT, 0};
        ::poll(&p, 1, 100);
      }
    }
  }
  // Reads whatever arrives within timeout_ms (at most max bytes).
  std::vector<std::uint8_t> read_some(int timeout_ms, std::size_t max = 4096) const {
    std::vector<std::uint8_t> out(max);
    pollfd p{master_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) {
      return {};
    }
    const ssize_t n = ::read(master_, out.data(), out.size());
    out.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return out;
  }
  // Reads exactly n bytes or fails after timeout_ms.
  std::vector<std::uint8_t> read_exact(std::size_t n, int timeout_ms) const {
    std::vector<std::uint8_t> out;
    for (int waited = 0; out.size() < n && waited < timeout_ms; waited += 10) {
      auto chunk = read_some(10, n - out.size());
      out.insert(out.end(), chunk.begin(), chunk.end());
    }
    return out;
  }

 private:
  int master_ = -1;
  int slave_keep_ = -1;
  std::string slave_name_;
};

}  // namespace deckhand::testing
