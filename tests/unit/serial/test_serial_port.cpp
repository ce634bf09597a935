// SerialPort against a real tty: the slave side of a pseudo-terminal.
#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <termios.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <numeric>
#include <thread>
#include <vector>

#include "core/alloc_counter.h"
#include "core/clock.h"
#include "drivers/serial/serial_port.h"
#include "drivers/serial/termios2.h"
#include "tests/support/pty_pair.h"

namespace deckhand::serial {
namespace {

using testing::PtyPair;

// What this kernel path can express. On a Linux kernel both are true; qemu-user 7.2 (the cross
// flavours' test runner) translates neither TCGETS2 nor the B921600 cflag code, and there
// SerialPort must refuse the rate as a value (kUnsupportedBaud) instead of opening at a wrong
// speed. The tests check whichever behaviour applies and say which.
bool has_termios2(int fd) {
  std::uint32_t in = 0;
  std::uint32_t out = 0;
  return detail::get_baud_termios2(fd, in, out) == 0;
}
bool classic_rate_round_trips(int fd, speed_t code) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    return false;
  }
  cfsetospeed(&t, code);
  cfsetispeed(&t, code);
  termios back{};
  return tcsetattr(fd, TCSANOW, &t) == 0 && tcgetattr(fd, &back) == 0 && cfgetospeed(&back) == code;
}

TEST(SerialPort, StandardBaudsAreRawAndReadBack) {
  for (std::uint32_t baud : {38400u, 115200u, 921600u}) {
    PtyPair pty;
    SerialPort port;
    SerialSettings s;
    s.baud = baud;
    const speed_t expected = baud == 38400 ? B38400 : baud == 115200 ? B115200 : B921600;
    {
      PtyPair probe;
      if (!has_termios2(probe.master_fd()) &&
          !classic_rate_round_trips(probe.master_fd(), expected)) {
        std::printf(
            "note: %u baud cannot be expressed on this kernel path (qemu-user?): "
            "checking that open() refuses it\n",
            baud);
        EXPECT_EQ(port.open(pty.slave_path().c_str(), s), SerialStatus::kUnsupportedBaud);
        EXPECT_FALSE(port.is_open());
        continue;
      }
    }
    ASSERT_EQ(port.open(pty.slave_path().c_str(), s), SerialStatus::kOk) << baud;
    EXPECT_EQ(port.actual_baud(), baud);
    termios t{};
    ASSERT_EQ(tcgetattr(port.fd(), &t), 0);
    EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);
    EXPECT_EQ(t.c_oflag & OPOST, 0u);
    EXPECT_EQ(t.c_iflag & (ICRNL | IXON | ISTRIP), 0u);
    EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
    EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB), 0u);
    // A standard rate is stored as its Bxxx code, visible to old-termios tools.
    EXPECT_EQ(cfgetospeed(&t), expected);
  }
}

// What termios2/BOTHER does on a pty (documented in docs/links.md): the pty driver has no
// divisor, so the kernel keeps the requested rate verbatim and c_cflag carries BOTHER. The pty
// driver's set_termios forces CS8 and clears PARENB (drivers/tty/pty.c), so 8E2 reads back as
// 8N2: effective_settings() must say so rather than echo what was asked.
TEST(SerialPort, SbusRateThroughBotherOnPty) {
  PtyPair pty;
  SerialPort port;
  if (!has_termios2(pty.master_fd())) {
    std::printf(
        "note: no TCGETS2/TCSETS2 on this kernel path (qemu-user 7.2 does not translate "
        "them): checking that 100000 baud is refused, not approximated\n");
    EXPECT_EQ(port.open(pty.slave_path().c_str(), SerialSettings::sbus()),
              SerialStatus::kUnsupportedBaud);
    EXPECT_FALSE(port.is_open());
    return;
  }
  ASSERT_EQ(port.open(pty.slave_path().c_str(), SerialSettings::sbus()), SerialStatus::kOk);
  EXPECT_EQ(port.actual_baud(), 100000u);
  EXPECT_EQ(port.effective_settings().baud, 100000u);
  termios t{};
  ASSERT_EQ(tcgetattr(port.fd(), &t), 0);
  EXPECT_EQ(t.c_cflag & CBAUD, static_cast<tcflag_t>(0010000));  // BOTHER
  EXPECT_NE(t.c_cflag & CSTOPB, 0u);
  EXPECT_EQ(port.effective_settings().stop_bits, 2);
  EXPECT_EQ(t.c_cflag & PARENB, 0u);
  EXPECT_EQ(port.effective_settings().parity, Parity::kNone);
  EXPECT_EQ(port.settings().parity, Parity::kEven);
  // 1 start + 8 data + parity + 2 stop = 12 bits at 100 kbit/s.
  EXPECT_EQ(SerialSettings::sbus().char_time_ns(), 120'000);
}

TEST(SerialPort, EffectiveSettingsFollowWhatTheKernelStored) {
  PtyPair pty;
  SerialPort port;
  SerialSettings s;
  s.data_bits = 7;
  s.parity = Parity::kOdd;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), s), SerialStatus::kOk);
  termios t{};
  ASSERT_EQ(tcgetattr(port.fd(), &t), 0);
  // The pty driver keeps PARODD but drops PARENB and forces CS8.
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(port.effective_settings().data_bits, 8);
  EXPECT_EQ(port.effective_settings().parity, Parity::kNone);
  EXPECT_EQ(port.effective_settings().stop_bits, 1);
}

TEST(SerialPort, RejectsBadSettingsAndNonTty) {
  SerialPort port;
  SerialSettings s;
  s.stop_bits = 3;
  EXPECT_EQ(port.open("/dev/null", s), SerialStatus::kBadSettings);
  EXPECT_EQ(port.open("/dev/null", SerialSettings{}), SerialStatus::kNotATty);
  EXPECT_FALSE(port.is_open());
  EXPECT_EQ(port.open("/dev/does-not-exist-ttyX", SerialSettings{}), SerialStatus::kNoDevice);
  std::array<std::uint8_t, 4> buf{};
  EXPECT_EQ(port.read(buf, 0).status, SerialStatus::kNotOpen);
}

TEST(SerialPort, ExclusiveOpenRefusesSecondOpener) {
  PtyPair pty;
  SerialPort first;
  SerialPort second;
  ASSERT_EQ(first.open(pty.slave_path().c_str(), SerialSettings{}), SerialStatus::kOk);
  // TIOCEXCL is set (root ignores it, so the flock is what refuses us here). qemu-user does not
  // translate TIOCGEXCL, so the flag can only be read back natively.
  int excl = 0;
  if (ioctl(first.fd(), TIOCGEXCL, &excl) == 0) {
    EXPECT_EQ(excl, 1);
  } else {
    std::printf("note: TIOCGEXCL not available here (errno %d); checking the flock only\n", errno);
  }
  EXPECT_EQ(second.open(pty.slave_path().c_str(), SerialSettings{}), SerialStatus::kBusy);
  first.close();
  EXPECT_EQ(second.open(pty.slave_path().c_str(), SerialSettings{}), SerialStatus::kOk);
}

TEST(SerialPort, ReadsWhatTheDeviceSendsAndTimesOut) {
  PtyPair pty;
  SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), SerialSettings{}), SerialStatus::kOk);
  pty.release_slave();
  std::array<std::uint8_t, 64> buf{};
  IoResult r = port.read(buf, 20);
  EXPECT_EQ(r.status, SerialStatus::kTimeout);
  EXPECT_EQ(r.bytes, 0u);
  // Every byte value, including the ones a cooked tty would eat (XON/XOFF, CR, ^C, ^D).
  std::vector<std::uint8_t> all(256);
  std::iota(all.begin(), all.end(), 0);
  pty.write_all(all);
  std::vector<std::uint8_t> got;
  while (got.size() < all.size()) {
    r = port.read(buf, 500);
    ASSERT_EQ(r.status, SerialStatus::kOk);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.bytes));
  }
  EXPECT_EQ(got, all);
  // And the other way.
  ASSERT_EQ(port.write(all, 500).bytes, all.size());
  EXPECT_EQ(pty.read_exact(all.size(), 1000), all);
}

TEST(SerialPort, WriteGivesUpAtItsDeadline) {
  PtyPair pty;
  SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), SerialSettings{}), SerialStatus::kOk);
  // Nobody reads the master: the pty buffer fills and the write must stop at its deadline.
  std::vector<std::uint8_t> big(1 << 20, 0x55);
  const std::int64_t t0 = monotonic_ns();
  IoResult r = port.write(big, 50);
  const std::int64_t waited_ns = monotonic_ns() - t0;
  EXPECT_EQ(r.status, SerialStatus::kTimeout);
  EXPECT_GT(r.bytes, 0u);
  EXPECT_LT(r.bytes, big.size());
  EXPECT_GE(waited_ns, 50 * kNsPerMs);  // a lower bound only: it waited, it did not spin out
}

TEST(SerialPort, HangUpIsReportedAfterPendingBytes) {
  PtyPair pty;
  SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), SerialSettings{}), SerialStatus::kOk);
  pty.release_slave();
  const std::uint8_t last[] = {1, 2, 3};
  pty.write_all(last);
  std::array<std::uint8_t, 16> buf{};
  IoResult r = port.read(buf, 500);
  ASSERT_EQ(r.status, SerialStatus::kOk);
  EXPECT_EQ(r.bytes, 3u);
  pty.close_master();
  r = port.read(buf, 500);
  EXPECT_EQ(r.status, SerialStatus::kDisconnected);
  EXPECT_EQ(port.write(last, 50).status, SerialStatus::kDisconnected);
}

TEST(SerialPort, ReadAndWriteDoNotAllocate) {
  PtyPair pty;
  SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), SerialSettings{}), SerialStatus::kOk);
  std::array<std::uint8_t, 32> buf{};
  const std::uint8_t msg[] = {0x10, 0x00, 0x31};
  std::thread echo([&] {
    for (int i = 0; i < 100; ++i) {
      auto b = pty.read_exact(3, 1000);
      pty.write_all(b);
    }
  });
  AllocationScope scope;
  int echoed = 0;
  for (int i = 0; i < 100; ++i) {
    port.write(msg, 100);
    std::size_t got = 0;
    while (got < 3) {
      IoResult r = port.read(std::span(buf).subspan(got), 1000);
      if (!r.ok()) {
        break;
      }
      got += r.bytes;
    }
    echoed += got == 3 ? 1 : 0;
  }
  EXPECT_EQ(scope.allocations(), 0u);
  echo.join();
  EXPECT_EQ(echoed, 100);
}

}  // namespace
}  // namespace deckhand::serial
