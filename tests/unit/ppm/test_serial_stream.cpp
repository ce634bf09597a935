// SBUS through the serial layer on a pty: opened at 100000 baud via termios2, frames on the
// wire byte-exact. Host only: qemu-user does not implement the TCGETS2/TCSETS2 ioctls
// (ENOSYS), so no serial port opens under the cross flavours' emulator.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "drivers/ppm/sbus_emitter.h"
#include "drivers/ppm/serial_stream.h"
#include "sbus_decode.h"

namespace deckhand {
namespace {

ChannelFrame frame_of(std::vector<double> us) {
  ChannelFrame f;
  f.count = static_cast<int>(us.size());
  for (std::size_t i = 0; i < us.size(); ++i) {
    f.width_ns[i] = us_to_ns(us[i]);
  }
  return f;
}

TEST(SerialStream, SbusAt100000BaudOnAPtyAndFramesOnTheWire) {
  int master = -1, slave = -1;
  char name[128];
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  ::close(slave);
  ::fcntl(master, F_SETFL, O_NONBLOCK);
  std::string error;
  auto stream = SerialStream::open(name, serial::SerialSettings::sbus(), &error);
  ASSERT_TRUE(stream) << error;
  // A pty keeps the BOTHER speed; parity and stop bits need line hardware (a real UART).
  EXPECT_EQ(stream->link().port().actual_baud(), 100000u);
  const std::uint64_t generation = stream->generation();
  EXPECT_EQ(generation, 1u);

  SbusEmitter e(std::move(stream), 14'000'000);
  const ChannelFrame f = frame_of({1000, 2000, 1500, 1250, 1100, 1900});
  ASSERT_EQ(e.emit(f, 0), 0);
  ASSERT_EQ(e.emit(f, 0), 0);
  std::vector<std::uint8_t> got;
  std::uint8_t buf[64];
  for (int tries = 0; tries < 100 && got.size() < 50; ++tries) {
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) {
      got.insert(got.end(), buf, buf + n);
    } else {
      ::usleep(1000);
    }
  }
  ASSERT_EQ(got.size(), 50u) << "raw mode: no byte added, dropped or translated";
  EXPECT_EQ(got[0], 0x0F);
  EXPECT_EQ(got[24], 0x00);
  const auto ch = test::sbus_channels(got.data());
  EXPECT_EQ(ch[0], 192);
  EXPECT_EQ(ch[1], 1792);
  EXPECT_EQ(ch[2], 992);
  EXPECT_EQ(ch[3], 592);
  EXPECT_EQ(ch[4], 352);
  EXPECT_EQ(ch[5], 1632);
  EXPECT_EQ(ch[6], 992);
  EXPECT_EQ(e.stats().frames, 2u);
  // The far end goes away: writes fail as errors, counted, never block or crash.
  ::close(master);
  int failures = 0;
  for (int k = 0; k < 5; ++k) {
    failures += e.emit(f, 0) != 0;
  }
  EXPECT_GT(failures, 0);
  EXPECT_EQ(e.stats().errors + e.stats().short_writes, static_cast<std::uint64_t>(failures));
}

TEST(SerialStream, OpenFailureNamesTheDevice) {
  std::string error;
  EXPECT_FALSE(SerialStream::open("/dev/nonexistent-tty", serial::SerialSettings{}, &error));
  EXPECT_NE(error.find("/dev/nonexistent-tty"), std::string::npos);
}

}  // namespace
}  // namespace deckhand
