// Stick mapping: order, end points, trims, reversing, aux channels, clamping and bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rc/stick_mapper.h"

namespace deckhand {
namespace {

double us(const ChannelFrame& f, int channel_1based) {
  return f.width_ns[static_cast<std::size_t>(channel_1based - 1)] / 1000.0;
}

TEST(StickMapper, AetrCentresAndEnds) {
  const PpmConfig c = default_ppm_config();
  StickMapper m(c);
  ChannelFrame f;
  m.map(TransmitterInputs{}, f);
  ASSERT_EQ(f.count, 8);
  EXPECT_DOUBLE_EQ(us(f, 1), 1500.0);  // A roll
  EXPECT_DOUBLE_EQ(us(f, 2), 1500.0);  // E pitch
  EXPECT_DOUBLE_EQ(us(f, 3), 1000.0);  // T collective 0
  EXPECT_DOUBLE_EQ(us(f, 4), 1500.0);  // R yaw
  EXPECT_DOUBLE_EQ(us(f, 5), 1000.0);  // mode 0
  EXPECT_DOUBLE_EQ(us(f, 6), 1000.0);  // disarmed
  TransmitterInputs cmd;
  cmd.roll = 1.0;
  cmd.pitch = -1.0;
  cmd.collective = 0.75;
  cmd.yaw = 0.5;
  cmd.armed = true;
  cmd.mode = 2;
  m.map(cmd, f);
  EXPECT_DOUBLE_EQ(us(f, 1), 2000.0);
  EXPECT_DOUBLE_EQ(us(f, 2), 1000.0);
  EXPECT_DOUBLE_EQ(us(f, 3), 1750.0);
  EXPECT_DOUBLE_EQ(us(f, 4), 1750.0);
  EXPECT_DOUBLE_EQ(us(f, 5), 2000.0);
  EXPECT_DOUBLE_EQ(us(f, 6), 2000.0);
  EXPECT_EQ(m.stats().clamped, 0u);
}

TEST(StickMapper, TaerOrderPutsThrottleFirst) {
  PpmConfig c = default_ppm_config();
  c.channel_order = "TAER";
  c.stick_channel = {1, 2, 0, 3};
  StickMapper m(c);
  TransmitterInputs cmd;
  cmd.collective = 1.0;
  cmd.roll = -0.5;
  ChannelFrame f;
  m.map(cmd, f);
  EXPECT_DOUBLE_EQ(us(f, 1), 2000.0);
  EXPECT_DOUBLE_EQ(us(f, 2), 1250.0);
  EXPECT_DOUBLE_EQ(us(f, 3), 1500.0);
}

TEST(StickMapper, EndPointsTrimAndReverse) {
  PpmConfig c = default_ppm_config();
  c.channels[0] = {1100.0, 1900.0, 20.0, false, 1500.0};  // roll: trimmed
  c.channels[1] = {1000.0, 2000.0, 0.0, true, 1500.0};    // pitch: reversed
  StickMapper m(c);
  TransmitterInputs cmd;
  cmd.roll = 0.5;
  cmd.pitch = 0.25;
  ChannelFrame f;
  m.map(cmd, f);
  EXPECT_DOUBLE_EQ(us(f, 1), 1500.0 + 20.0 + 0.5 * 400.0);
  EXPECT_DOUBLE_EQ(us(f, 2), 1500.0 - 0.25 * 500.0);
  // Trim pushes full stick past the end point: clamped there, and counted.
  cmd.roll = 1.0;
  m.map(cmd, f);
  EXPECT_DOUBLE_EQ(us(f, 1), 1900.0);
  EXPECT_EQ(m.stats().clamped, 1u);
  EXPECT_EQ(m.stats().clamped_per_channel[0], 1u);
}

TEST(StickMapper, OutOfRangeAndNonFiniteInputsAreCountedNotFlown) {
  const PpmConfig c = default_ppm_config();
  StickMapper m(c);
  TransmitterInputs cmd;
  cmd.roll = 7.0;
  cmd.yaw = -1e300;
  cmd.pitch = std::numeric_limits<double>::quiet_NaN();
  cmd.collective = std::numeric_limits<double>::infinity();
  cmd.mode = 9;
  ChannelFrame f;
  m.map(cmd, f);
  EXPECT_DOUBLE_EQ(us(f, 1), 2000.0);
  EXPECT_DOUBLE_EQ(us(f, 4), 1000.0);
  EXPECT_DOUBLE_EQ(us(f, 2), 1500.0);  // failsafe value of pitch
  EXPECT_DOUBLE_EQ(us(f, 3), 1000.0);  // failsafe value of collective
  EXPECT_DOUBLE_EQ(us(f, 5), 1000.0);  // mode 0 instead of the unknown mode
  EXPECT_EQ(m.stats().clamped, 2u);
  EXPECT_EQ(m.stats().nonfinite, 2u);
  EXPECT_EQ(m.stats().bad_mode, 1u);
  for (int i = 1; i <= 8; ++i) {
    EXPECT_GE(us(f, i), 1000.0);
    EXPECT_LE(us(f, i), 2000.0);
  }
}

TEST(StickMapper, SubMicrosecondResolutionIsKept) {
  const PpmConfig c = default_ppm_config();
  StickMapper m(c);
  TransmitterInputs cmd;
  cmd.roll = 0.0011;  // 0.55 µs
  ChannelFrame f;
  m.map(cmd, f);
  EXPECT_EQ(f.width_ns[0], 1'500'550);
}

}  // namespace
}  // namespace deckhand
