// Gx1Driver against the GX1 emulator on a pty: the start-up dialogue byte for byte, then
// streaming through split packets, garbage, bad checksums, pauses and a slow trickle.
#include <gtest/gtest.h>

#include "core/alloc_counter.h"
#include "driver_test_util.h"
#include "drivers/imu/gx1_driver.h"
#include "tests/support/imu_emulators.h"

namespace deckhand::imu {
namespace {

using testing::Gx1Emulator;
using testing::PtyPair;
using testing::StreamFaults;

ImuConfig gx1_config() {
  ImuConfig c;
  c.protocol = ImuProtocol::kGx1;
  c.baud = 38400;
  c.reply_timeout_ms = 300;
  return c;
}

void expect_values(const std::vector<ImuSample>& got, const std::vector<int>& sent,
                   const gx1::Gains& g) {
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto truth = testing::sample_state(sent[k]);
    const ImuSample& s = got[k];
    ASSERT_TRUE(s.has_attitude);
    EXPECT_NEAR(s.attitude_NB.yaw_rad, truth.attitude_NB.yaw_rad, 1e-4) << k;
    EXPECT_NEAR(s.attitude_NB.roll_rad, truth.attitude_NB.roll_rad, 1e-4) << k;
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(s.accel_B_m_s2[a], truth.accel_B_m_s2[a],
                  kStandardGravity_m_s2 * g.accel_gain_scale / 32768000.0)
          << k;
      EXPECT_NEAR(s.gyro_B_rad_s[a], truth.gyro_B_rad_s[a], g.gyro_gain_scale / 32768000.0) << k;
    }
    // Two ticks per sample, unwrapped across the uint16 wrap right after start.
    EXPECT_EQ(s.device_ticks - got[0].device_ticks, 2 * (sent[k] - sent[0])) << k;
    EXPECT_LE(s.t_ns, s.t_arrival_ns);
    if (k > 0) {
      EXPECT_GE(s.t_ns, got[k - 1].t_ns);
    }
  }
}

TEST(Gx1Driver, StartupDialogueIsByteExact) {
  PtyPair pty;
  Gx1Emulator emu(pty);
  emu.set_samples_to_send(20);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {38400}), serial::SerialStatus::kOk);
  pty.release_slave();
  Gx1Driver driver(gx1_config());
  const StartupReport rep = driver.start(port);
  ASSERT_EQ(rep.status, ImuStatus::kOk) << rep.failed_step;
  EXPECT_EQ(rep.gyro_gain_scale, 7000);
  EXPECT_EQ(rep.accel_gain_scale, 8500);
  EXPECT_EQ(rep.mag_gain_scale, 2000);
  const auto got = collect(driver, port, 20);
  emu.stop();
  using Bytes = std::vector<std::uint8_t>;
  EXPECT_EQ(emu.commands(), (std::vector<Bytes>{{0x10, 0x00, 0x00},
                                                {0x28, 0x00, 0x82},
                                                {0x28, 0x00, 0xE6},
                                                {0x28, 0x00, 0xE8},
                                                {0x10, 0x00, 0x31}}));
  expect_values(got, emu.sent_indices(), emu.gains());
}

TEST(Gx1Driver, SurvivesSplitsGarbageBadChecksumsAndPauses) {
  PtyPair pty;
  StreamFaults f;
  f.split_every = 2;
  f.garbage_every = 5;
  f.bad_checksum_every = 7;
  f.pause_every = 50;
  Gx1Emulator emu(pty, f, 11);
  emu.set_samples_to_send(300);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {38400}), serial::SerialStatus::kOk);
  pty.release_slave();
  Gx1Driver driver(gx1_config());
  ASSERT_EQ(driver.start(port).status, ImuStatus::kOk);
  const auto got = collect(driver, port, 300);
  emu.stop();
  const auto sent = emu.sent_indices();
  ASSERT_EQ(sent.size(), 300u);
  expect_values(got, sent, emu.gains());
  const ImuStats st = driver.stats();
  EXPECT_EQ(st.samples, 300u);
  EXPECT_GE(st.bad_checksum, 300u / 7);  // every corrupted packet was seen and rejected
  EXPECT_GT(st.skipped_bytes, 0u);
  EXPECT_EQ(st.clock_restarts, 0u);
}

TEST(Gx1Driver, SlowTrickleAndQuaternionMode) {
  PtyPair pty;
  StreamFaults f;
  f.trickle = true;
  Gx1Emulator emu(pty, f, 12);
  emu.set_samples_to_send(25);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {38400}), serial::SerialStatus::kOk);
  pty.release_slave();
  ImuConfig c = gx1_config();
  c.gx1_command = gx1::kCmdQuaternionVectors;
  Gx1Driver driver(c);
  ASSERT_EQ(driver.start(port).status, ImuStatus::kOk);
  const auto got = collect(driver, port, 25);
  emu.stop();
  EXPECT_EQ(emu.commands().back(), (std::vector<std::uint8_t>{0x10, 0x00, 0x0C}));
  const auto sent = emu.sent_indices();
  ASSERT_EQ(got.size(), sent.size());
  ASSERT_EQ(got.size(), 25u);
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto truth = testing::sample_state(sent[k]);
    EXPECT_NEAR(wrap_pi(got[k].attitude_NB.yaw_rad - truth.attitude_NB.yaw_rad), 0, 1e-3);
    EXPECT_NEAR(got[k].gyro_B_rad_s.y(), truth.gyro_B_rad_s.y(), 1e-3);
  }
}

TEST(Gx1Driver, SilentDeviceNamesTheFailedStep) {
  PtyPair pty;
  Gx1Emulator emu(pty);
  emu.set_mute(true);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {38400}), serial::SerialStatus::kOk);
  pty.release_slave();
  ImuConfig c = gx1_config();
  c.reply_timeout_ms = 50;
  c.retries = 2;
  Gx1Driver driver(c);
  const StartupReport rep = driver.start(port);
  emu.stop();
  EXPECT_EQ(rep.status, ImuStatus::kNoReply);
  EXPECT_STREQ(rep.failed_step, "read gyro gain scale (EEPROM 130)");
  // Two attempts at the first EEPROM read after the stop command.
  EXPECT_EQ(emu.commands().size(), 3u);
}

TEST(Gx1Driver, PollDoesNotAllocate) {
  PtyPair pty;
  StreamFaults f;
  f.garbage_every = 3;
  Gx1Emulator emu(pty, f, 13);
  emu.set_samples_to_send(100);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {38400}), serial::SerialStatus::kOk);
  pty.release_slave();
  Gx1Driver driver(gx1_config());
  ASSERT_EQ(driver.start(port).status, ImuStatus::kOk);
  ImuDriver::SampleBuffer buf;
  std::size_t total = 0;
  AllocationScope scope;
  for (int i = 0; i < 5000 && total < 100; ++i) {
    serial::IoResult io;
    total += driver.poll(port, 200, buf, io);
    if (io.status == serial::SerialStatus::kTimeout) {
      break;
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
  emu.stop();
  EXPECT_EQ(total, 100u);
}

TEST(Gx1Driver, UnplugIsReportedAsDisconnect) {
  PtyPair pty;
  Gx1Emulator emu(pty);
  emu.set_samples_to_send(5);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {38400}), serial::SerialStatus::kOk);
  pty.release_slave();
  Gx1Driver driver(gx1_config());
  ASSERT_EQ(driver.start(port).status, ImuStatus::kOk);
  collect(driver, port, 5);
  emu.stop();
  pty.close_master();
  ImuDriver::SampleBuffer buf;
  serial::IoResult io;
  EXPECT_EQ(driver.poll(port, 200, buf, io), 0u);
  EXPECT_EQ(io.status, serial::SerialStatus::kDisconnected);
}

}  // namespace
}  // namespace deckhand::imu
