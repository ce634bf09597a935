// The MAVLink transports (drivers/mavlink) against real kernel peers: a TCP listener on the
// loopback (frames both ways, the peer closing is a failure, reopening connects again), a UDP
// listener and sender talking to each other, and a pty as the serial port (hang-up is a
// failure, reopen after the device returns).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <thread>

#include "drivers/mavlink/make_link.h"
#include "drivers/mavlink/serial_mavlink_link.h"
#include "drivers/mavlink/tcp_link.h"
#include "drivers/mavlink/udp_link.h"
#include "drivers/serial/termios2.h"
#include "tests/support/pty_pair.h"

namespace deckhand::mavlink_link {
namespace {

int listener(int& port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  EXPECT_EQ(::listen(fd, 2), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  port = ntohs(a.sin_port);
  return fd;
}

long read_some(companion::ByteLink& l, std::span<std::uint8_t> out) {
  for (int i = 0; i < 50; ++i) {
    const long n = l.read(out, 20);
    if (n != 0) {
      return n;
    }
  }
  return 0;
}

TEST(TcpLink, FramesBothWaysAndReconnect) {
  int port = 0;
  const int lfd = listener(port);
  TcpLink link("127.0.0.1", port);
  ASSERT_TRUE(link.open());
  int peer = ::accept(lfd, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  const std::array<std::uint8_t, 5> out{0xFD, 1, 2, 3, 4};
  ASSERT_TRUE(link.write(out));
  std::array<std::uint8_t, 16> got{};
  ASSERT_EQ(::recv(peer, got.data(), got.size(), 0), 5);
  EXPECT_EQ(got[4], 4);
  ASSERT_EQ(::send(peer, out.data(), 3, 0), 3);
  std::array<std::uint8_t, 64> in{};
  EXPECT_EQ(read_some(link, in), 3);
  EXPECT_EQ(link.read(in, 10), 0);  // nothing more: a timeout, not a failure
  ::close(peer);                    // the autopilot (SITL) went away
  EXPECT_EQ(read_some(link, in), -1);
  EXPECT_FALSE(link.is_open());
  ASSERT_TRUE(link.open());  // and came back
  peer = ::accept(lfd, nullptr, nullptr);
  ASSERT_GE(peer, 0);
  ASSERT_TRUE(link.write(out));
  EXPECT_EQ(::recv(peer, got.data(), got.size(), 0), 5);
  ::close(peer);
  ::close(lfd);
  TcpLink nobody("127.0.0.1", port);
  EXPECT_FALSE(nobody.open());  // refused: the caller retries later
  EXPECT_FALSE(TcpLink("not-an-address", 1).open());
}

TEST(UdpLink, ListenerAnswersTheSender) {
  UdpLink server("127.0.0.1", 0, true);
  ASSERT_TRUE(server.open());
  const int port = server.local_port();
  ASSERT_GT(port, 0);
  const std::array<std::uint8_t, 4> hello{0xFD, 9, 9, 9};
  EXPECT_FALSE(server.write(hello));  // nobody to answer yet
  UdpLink client("127.0.0.1", port, false);
  ASSERT_TRUE(client.open());
  ASSERT_TRUE(client.write(hello));
  ASSERT_TRUE(client.write(hello));
  std::array<std::uint8_t, 1024> in{};
  EXPECT_EQ(read_some(server, in), 8);  // both datagrams, whole
  ASSERT_TRUE(server.write(std::array<std::uint8_t, 2>{7, 8}));
  EXPECT_EQ(read_some(client, in), 2);
  EXPECT_EQ(in[1], 8);
}

// Whether this kernel path can hold 921600 baud on a tty, through termios2 or the classic
// B921600 code. A Linux kernel can. qemu-user 7.2 (the cross flavours' test runner) can do
// neither: TCGETS2/TCSETS2 are not emulated (ENOSYS), and its termios translation knows the
// c_cflag speed codes only up to B460800, so tcsetattr() with B921600 returns 0 while the host
// tty is set to B0 (hang-up) and reads back as B0. SerialPort must then refuse the rate.
bool can_hold_921600() {
  testing::PtyPair probe;
  std::uint32_t in = 0;
  std::uint32_t out = 0;
  if (serial::detail::get_baud_termios2(probe.master_fd(), in, out) == 0) {
    return true;
  }
  termios t{};
  termios back{};
  if (tcgetattr(probe.master_fd(), &t) != 0) {
    return false;
  }
  cfsetospeed(&t, B921600);
  cfsetispeed(&t, B921600);
  return tcsetattr(probe.master_fd(), TCSANOW, &t) == 0 &&
         tcgetattr(probe.master_fd(), &back) == 0 && cfgetospeed(&back) == B921600;
}

TEST(SerialMavlinkLink, PtyBothWaysAndHangUp) {
  std::uint32_t baud = 921600;  // the usual companion-port rate
  if (!can_hold_921600()) {
    std::printf(
        "note: 921600 baud cannot be expressed on this kernel path (qemu-user?): checking that "
        "open() refuses it, then the link at 115200\n");
    testing::PtyPair fast_pty;
    SerialMavlinkLink fast(fast_pty.slave_path(), 921600);
    EXPECT_FALSE(fast.open());
    EXPECT_EQ(fast.last_status(), serial::SerialStatus::kUnsupportedBaud);
    baud = 115200;
  }
  testing::PtyPair pty;
  SerialMavlinkLink link(pty.slave_path(), baud);
  ASSERT_TRUE(link.open()) << serial::to_string(link.last_status());
  pty.release_slave();
  const std::array<std::uint8_t, 3> out{0xFD, 0x10, 0x20};
  ASSERT_TRUE(link.write(out));
  std::array<std::uint8_t, 8> got{};
  ASSERT_EQ(::read(pty.master_fd(), got.data(), got.size()), 3);
  ASSERT_EQ(::write(pty.master_fd(), out.data(), 2), 2);
  std::array<std::uint8_t, 64> in{};
  EXPECT_EQ(read_some(link, in), 2);
  pty.close_master();  // the USB adapter unplugged
  EXPECT_EQ(read_some(link, in), -1);
  EXPECT_FALSE(link.is_open());
  EXPECT_FALSE(SerialMavlinkLink("/dev/nonexistent-tty", 57600).open());
}

TEST(MakeLink, EachKindItsTransport) {
  std::string why;
  EXPECT_STREQ(make_link(*parse_link_spec("tcp:127.0.0.1:5760", &why))->name(),
               "tcp:127.0.0.1:5760");
  EXPECT_STREQ(make_link(*parse_link_spec("udp:0.0.0.0:14550", &why))->name(), "udp:0.0.0.0:14550");
  EXPECT_STREQ(make_link(*parse_link_spec("udpout:127.0.0.1:14580", &why))->name(),
               "udpout:127.0.0.1:14580");
  EXPECT_STREQ(make_link(*parse_link_spec("serial:/dev/ttyS9:57600", &why))->name(),
               "serial:/dev/ttyS9:57600");
}

}  // namespace
}  // namespace deckhand::mavlink_link
