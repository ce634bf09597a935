// MipDriver against the MIP emulator on a pty.
#include <gtest/gtest.h>

#include "driver_test_util.h"
#include "drivers/imu/mip_driver.h"
#include "tests/support/imu_emulators.h"

namespace deckhand::imu {
namespace {

using testing::MipEmulator;
using testing::PtyPair;
using testing::StreamFaults;

ImuConfig mip_config() {
  ImuConfig c;
  c.protocol = ImuProtocol::kMip;
  c.baud = 115200;
  c.rate_hz = 100;
  c.reply_timeout_ms = 300;
  return c;
}

std::vector<std::uint8_t> bytes_of(std::size_t (*enc)(std::span<std::uint8_t>)) {
  mip::Buffer b;
  const std::size_t n = enc(b);
  return {b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n)};
}

TEST(MipDriver, StartupDialogueIsByteExactAndStreams) {
  PtyPair pty;
  StreamFaults f;
  f.split_every = 3;
  f.garbage_every = 4;
  f.bad_checksum_every = 9;
  f.pause_every = 40;
  MipEmulator emu(pty, f);
  emu.set_samples_to_send(200);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {115200}), serial::SerialStatus::kOk);
  pty.release_slave();
  MipDriver driver(mip_config());
  const StartupReport rep = driver.start(port);
  ASSERT_EQ(rep.status, ImuStatus::kOk) << rep.failed_step;
  EXPECT_EQ(rep.base_rate_hz, 1000);
  EXPECT_EQ(rep.decimation, 10);
  const auto got = collect(driver, port, 200);
  emu.stop();

  mip::Buffer fmt;
  const mip::FormatEntry entries[] = {{mip::kFieldScaledAccel, 10},
                                      {mip::kFieldScaledGyro, 10},
                                      {mip::kFieldQuaternion, 10},
                                      {mip::kFieldEuler, 10},
                                      {mip::kFieldInternalTimestamp, 10}};
  const std::size_t fmt_len = mip::encode_imu_message_format(entries, fmt);
  const std::vector<std::vector<std::uint8_t>> expected = {
      {0x75, 0x65, 0x01, 0x02, 0x02, 0x01, 0xE0, 0xC6},  // ping, as published
      bytes_of(mip::encode_set_idle),
      bytes_of(mip::encode_get_imu_base_rate),
      {fmt.begin(), fmt.begin() + static_cast<std::ptrdiff_t>(fmt_len)},
      bytes_of(mip::encode_resume)};
  EXPECT_EQ(emu.commands(), expected);

  const auto sent = emu.sent_indices();
  ASSERT_EQ(sent.size(), 200u);
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto truth = testing::sample_state(sent[k]);
    ASSERT_TRUE(got[k].has_attitude);
    EXPECT_NEAR(got[k].attitude_NB.yaw_rad, truth.attitude_NB.yaw_rad, 1e-6);
    EXPECT_NEAR(got[k].accel_B_m_s2.z(), truth.accel_B_m_s2.z(), 1e-5);
    EXPECT_NEAR(got[k].gyro_B_rad_s.x(), truth.gyro_B_rad_s.x(), 1e-6);
    // 625 ticks of 16 µs per sample, unwrapped across the uint32 wrap.
    EXPECT_EQ(got[k].device_ticks - got[0].device_ticks, 625 * (sent[k] - sent[0]));
  }
  EXPECT_GE(driver.stats().bad_checksum, 200u / 9);
}

TEST(MipDriver, TrickledRepliesAndData) {
  PtyPair pty;
  StreamFaults f;
  f.trickle = true;
  MipEmulator emu(pty, f);
  emu.set_samples_to_send(10);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {115200}), serial::SerialStatus::kOk);
  pty.release_slave();
  MipDriver driver(mip_config());
  ASSERT_EQ(driver.start(port).status, ImuStatus::kOk);
  EXPECT_EQ(collect(driver, port, 10).size(), 10u);
  emu.stop();
}

TEST(MipDriver, NackNamesTheStepAndCode) {
  PtyPair pty;
  MipEmulator emu(pty);
  emu.refuse(mip::kCmdImuMessageFormat, 0x03);
  emu.start();
  serial::SerialPort port;
  ASSERT_EQ(port.open(pty.slave_path().c_str(), {115200}), serial::SerialStatus::kOk);
  pty.release_slave();
  MipDriver driver(mip_config());
  const StartupReport rep = driver.start(port);
  emu.stop();
  EXPECT_EQ(rep.status, ImuStatus::kNack);
  EXPECT_EQ(rep.nack_code, 3);
  EXPECT_STREQ(rep.failed_step, "IMU message format");
}

}  // namespace
}  // namespace deckhand::imu
