// The reconnect state machine, driven with explicit times, against ptys reached through a
// stable symlink (as /dev/serial/by-id/... is for a USB adapter that comes back as another tty).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "drivers/serial/serial_link.h"
#include "tests/support/pty_pair.h"

namespace deckhand::serial {
namespace {

using testing::PtyPair;

std::string temp_link_path() {
  return (std::filesystem::temp_directory_path() /
          ("deckhand-link-" + std::to_string(::getpid()) + "-" + std::to_string(std::rand())))
      .string();
}

TEST(SerialLink, ReconnectsWithBackoffAfterUnplug) {
  const std::string link = temp_link_path();
  BackoffPolicy policy{100, 1000};  // ns, since the test drives the clock itself
  SerialLink sl(link, SerialSettings{}, policy);

  // Nothing there yet: one attempt, then waiting with growing back-off.
  EXPECT_EQ(sl.service(0), LinkState::kWaiting);
  EXPECT_EQ(sl.stats().last_error, SerialStatus::kNoDevice);
  EXPECT_EQ(sl.next_attempt_ns(), 100);
  EXPECT_EQ(sl.service(50), LinkState::kWaiting);  // too early: no attempt
  EXPECT_EQ(sl.stats().open_attempts, 1u);
  EXPECT_EQ(sl.service(100), LinkState::kWaiting);
  EXPECT_EQ(sl.next_attempt_ns(), 300);  // 100 + 200
  EXPECT_EQ(sl.service(300), LinkState::kWaiting);
  EXPECT_EQ(sl.next_attempt_ns(), 700);  // 300 + 400
  for (std::int64_t t = 700; t < 20000; t += 1) {
    sl.service(t);
  }
  EXPECT_EQ(sl.current_backoff_ns(), 1000);  // capped
  const auto attempts_before_plug = sl.stats().open_attempts;
  EXPECT_LT(attempts_before_plug, 30u);

  auto pty = std::make_unique<PtyPair>();
  std::filesystem::create_symlink(pty->slave_path(), link);
  std::int64_t t = 20000;
  while (sl.service(t) != LinkState::kConnected && t < 30000) {
    ++t;
  }
  ASSERT_TRUE(sl.connected());
  EXPECT_EQ(sl.generation(), 1u);
  pty->release_slave();

  std::array<std::uint8_t, 8> buf{};
  const std::uint8_t hello[] = {0x75, 0x65};
  pty->write_all(hello);
  IoResult r = sl.read(buf, 500, t);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.bytes, 2u);

  // Unplug: the read reports it, the link closes and schedules a retry.
  pty.reset();
  r = sl.read(buf, 500, t);
  EXPECT_EQ(r.status, SerialStatus::kDisconnected);
  EXPECT_EQ(sl.state(), LinkState::kWaiting);
  EXPECT_EQ(sl.stats().disconnects, 1u);
  EXPECT_EQ(sl.next_attempt_ns(), t + 100);
  EXPECT_EQ(sl.read(buf, 0, t).status, SerialStatus::kNotOpen);

  // Re-plugged as a different tty behind the same name.
  auto pty2 = std::make_unique<PtyPair>();
  std::filesystem::remove(link);
  std::filesystem::create_symlink(pty2->slave_path(), link);
  EXPECT_EQ(sl.service(t + 50), LinkState::kWaiting);
  EXPECT_EQ(sl.service(t + 100), LinkState::kConnected);
  EXPECT_EQ(sl.generation(), 2u);
  pty2->release_slave();
  const std::uint8_t again[] = {0x31};
  pty2->write_all(again);
  r = sl.read(buf, 500, t + 100);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(buf[0], 0x31);
  std::filesystem::remove(link);
}

TEST(SerialLink, OwnerCanDropAStalledDevice) {
  PtyPair pty;
  SerialLink sl(pty.slave_path(), SerialSettings{}, BackoffPolicy{10, 100});
  ASSERT_EQ(sl.service(0), LinkState::kConnected);
  sl.drop(5);
  EXPECT_EQ(sl.state(), LinkState::kWaiting);
  EXPECT_EQ(sl.service(15), LinkState::kConnected);
  EXPECT_EQ(sl.generation(), 2u);
}

}  // namespace
}  // namespace deckhand::serial
