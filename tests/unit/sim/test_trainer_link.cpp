// The simulator's trainer path (issue 9): PPM frames from the real StickMapper come back as the
// sticks the vehicle obeys, with the channel order, end points, trims and reversing of [ppm],
// after the chain's latency; without frames the pilot's sticks return.
#include <gtest/gtest.h>

#include <cmath>

#include "core/alloc_counter.h"
#include "rc/stick_mapper.h"
#include "sim/trainer_link.h"

namespace deckhand::sim {
namespace {

constexpr std::int64_t kFrame = 22'500'000;

TransmitterInputs inputs(const StickCommand& s) {
  TransmitterInputs t;
  t.collective = s.collective;
  t.roll = s.roll;
  t.pitch = s.pitch;
  t.yaw = s.yaw;
  t.armed = true;
  return t;
}

void expect_near(const StickCommand& a, const StickCommand& b, double tol) {
  EXPECT_NEAR(a.collective, b.collective, tol);
  EXPECT_NEAR(a.roll, b.roll, tol);
  EXPECT_NEAR(a.pitch, b.pitch, tol);
  EXPECT_NEAR(a.yaw, b.yaw, tol);
}

TEST(TrainerLink, SticksComeBackThroughAnyChannelMapping) {
  PpmConfig c = default_ppm_config();
  c.channel_order = "TAER";
  c.stick_channel = {1, 2, 0, 3};
  c.channels[2].reversed = true;  // elevator reversed on this transmitter
  c.channels[1].trim_us = 20.0;   // aileron trimmed
  c.channels[3].min_us = 1100.0;  // rudder end points narrowed
  c.channels[3].max_us = 1900.0;
  StickMapper mapper(c);
  TrainerLinkParams p;
  p.latency_s = 0.0;
  TrainerLink link(c, p);
  const StickCommand want{0.63, -0.4, 0.25, 0.8};
  ChannelFrame f;
  mapper.map(inputs(want), f);
  link.push(f, 0);
  // Channel widths are whole nanoseconds of whole-µs-rounded values: within 1 µs of range.
  expect_near(link.sticks_at(0), want, 1.0 / 400.0);
  EXPECT_TRUE(link.trainer_active());
}

TEST(TrainerLink, LatencyThenTheNewestFrameAndPilotSticksWithoutSignal) {
  const PpmConfig c = default_ppm_config();
  StickMapper mapper(c);
  TrainerLinkParams p;
  p.latency_s = 0.05;
  p.signal_timeout_s = 0.1;
  p.pilot_sticks = StickCommand{0.45, 0.0, 0.0, 0.0};
  TrainerLink link(c, p);
  // Frames every 22.5 ms, the roll stick stepping by 0.1 each.
  for (int k = 0; k < 10; ++k) {
    ChannelFrame f;
    mapper.map(inputs(StickCommand{0.5, 0.1 * k - 0.5, 0.0, 0.0}), f);
    link.push(f, k * kFrame);
  }
  // Before the first frame's delay has passed: the pilot.
  expect_near(link.sticks_at(49'000'000), p.pilot_sticks, 1e-12);
  EXPECT_FALSE(link.trainer_active());
  // Then each frame 50 ms after it was sent.
  EXPECT_NEAR(link.sticks_at(50'000'000).roll, -0.5, 0.003);
  EXPECT_NEAR(link.sticks_at(50'000'000 + 3 * kFrame).roll, -0.2, 0.003);
  EXPECT_NEAR(link.sticks_at(50'000'000 + 9 * kFrame + 1).roll, 0.4, 0.003);
  EXPECT_TRUE(link.trainer_active());
  // The train stops: the last frame holds for the timeout, then the pilot's sticks.
  const std::int64_t last = 9 * kFrame + 50'000'000;
  EXPECT_TRUE((link.sticks_at(last + 99'000'000), link.trainer_active()));
  expect_near(link.sticks_at(last + 101'000'000), p.pilot_sticks, 1e-12);
  EXPECT_FALSE(link.trainer_active());
  EXPECT_EQ(link.frames(), 10u);
  EXPECT_EQ(link.dropped(), 0u);
}

TEST(TrainerLink, NoAllocationAndABoundedQueue) {
  const PpmConfig c = default_ppm_config();
  StickMapper mapper(c);
  TrainerLinkParams p;
  p.latency_s = 10.0;  // nothing comes out: the queue fills
  TrainerLink link(c, p);
  ChannelFrame f;
  mapper.map(inputs(StickCommand{0.5, 0.0, 0.0, 0.0}), f);
  AllocationScope scope;
  for (int k = 0; k < 100; ++k) {
    link.push(f, k * kFrame);
    (void)link.sticks_at(k * kFrame);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(link.dropped(), 100u - TrainerLink::kQueue);
}

}  // namespace
}  // namespace deckhand::sim
