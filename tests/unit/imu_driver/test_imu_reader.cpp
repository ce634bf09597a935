// ImuReader: unplug and re-plug behind a stable name, and a device that stalls.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>

#include "core/clock.h"
#include "drivers/imu/imu_reader.h"
#include "tests/support/imu_emulators.h"

namespace deckhand::imu {
namespace {

using testing::Gx1Emulator;
using testing::PtyPair;

std::string link_path(const char* tag) {
  return (std::filesystem::temp_directory_path() /
          ("deckhand-imu-" + std::to_string(::getpid()) + tag))
      .string();
}

ImuConfig config_for(const std::string& path) {
  ImuConfig c;
  c.protocol = ImuProtocol::kGx1;
  c.device = path;
  c.reply_timeout_ms = 200;
  c.reconnect_initial_ms = 20;
  c.reconnect_max_ms = 100;
  c.stall_timeout_ms = 150;
  return c;
}

// Steps the reader until `want` samples came or `limit_ms` passed.
std::size_t run(ImuReader& r, std::size_t want, int limit_ms) {
  ImuDriver::SampleBuffer buf;
  std::size_t got = 0;
  const std::int64_t end = monotonic_ns() + limit_ms * kNsPerMs;
  while (got < want && monotonic_ns() < end) {
    got += r.step(monotonic_ns(), 20, buf);
    if (r.state() == ReaderState::kDisconnected) {
      ::usleep(5000);  // the owning loop's own rhythm
    }
  }
  return got;
}

TEST(ImuReader, ReconnectsAndRestartsAfterUnplug) {
  const std::string path = link_path("-a");
  auto pty = std::make_unique<PtyPair>();
  std::filesystem::create_symlink(pty->slave_path(), path);
  auto emu = std::make_unique<Gx1Emulator>(*pty);
  emu->set_samples_to_send(40);
  emu->start();
  const ImuConfig c = config_for(path);
  ImuReader reader(c, make_imu_driver(c));
  EXPECT_EQ(run(reader, 40, 5000), 40u);
  pty->release_slave();
  EXPECT_EQ(reader.stats().connections, 1u);

  // Unplug: the emulator goes, the tty hangs up, the name disappears.
  emu.reset();
  pty.reset();
  std::filesystem::remove(path);
  EXPECT_EQ(run(reader, 1, 300), 0u);
  EXPECT_EQ(reader.state(), ReaderState::kDisconnected);
  EXPECT_GE(reader.stats().disconnects + reader.stats().stalls, 1u);

  // Re-plugged as another tty behind the same name: start-up runs again, samples flow.
  auto pty2 = std::make_unique<PtyPair>();
  std::filesystem::create_symlink(pty2->slave_path(), path);
  Gx1Emulator emu2(*pty2);
  emu2.set_samples_to_send(30);
  emu2.start();
  EXPECT_EQ(run(reader, 30, 5000), 30u);
  emu2.stop();
  EXPECT_EQ(reader.stats().connections, 2u);
  EXPECT_EQ(emu2.commands().size(), 5u);  // the whole start-up dialogue again
  EXPECT_GE(reader.link_stats().open_failures, 1u);
  std::filesystem::remove(path);
}

TEST(ImuReader, StalledDeviceIsDroppedAndRestarted) {
  PtyPair pty;
  Gx1Emulator emu(pty);
  emu.set_samples_to_send(20);  // then silence, as if continuous mode was lost
  emu.start();
  const ImuConfig c = config_for(pty.slave_path());
  ImuReader reader(c, make_imu_driver(c));
  EXPECT_EQ(run(reader, 20, 5000), 20u);
  pty.release_slave();
  // No more samples: after the stall timeout the reader reconnects and redoes the start-up,
  // which restarts streaming (the emulator sends 20 more after every "start continuous").
  EXPECT_EQ(run(reader, 20, 5000), 20u);
  emu.stop();
  EXPECT_GE(reader.stats().stalls, 1u);
  EXPECT_EQ(reader.stats().connections, 2u);
}

}  // namespace
}  // namespace deckhand::imu
