// PilotInterpreter: the pilot's receiver channels → the flight machine's inputs. Switches, the
// override when the sticks the receiver shows differ from what deckhand sent, and a lost link.
#include <gtest/gtest.h>

#include "config/ppm_config.h"
#include "flight/pilot_input.h"

namespace deckhand::flight {
namespace {

constexpr std::int64_t kMs = 1'000'000;

PilotFrame frame(std::int64_t t_ns, bool arm, bool engage, bool land, double roll_us = 1500,
                 double pitch_us = 1500, double throttle_us = 1500, double yaw_us = 1500) {
  PilotFrame f;
  f.t_ns = t_ns;
  f.count = 16;
  f.width_us.fill(1500.0);
  // AETR, as the default [ppm] channel_order: channels 1-4; switches on 5, 6, 7.
  f.width_us[0] = roll_us;
  f.width_us[1] = pitch_us;
  f.width_us[2] = throttle_us;
  f.width_us[3] = yaw_us;
  f.width_us[4] = arm ? 1900.0 : 1100.0;
  f.width_us[5] = engage ? 1900.0 : 1100.0;
  f.width_us[6] = land ? 1900.0 : 1100.0;
  return f;
}

TEST(PilotInput, SwitchesBecomeFlightInputs) {
  PilotInterpreter p(PilotConfig{}, default_ppm_config());
  FlightInputs in;
  p.apply(frame(10 * kMs, false, false, false), 12 * kMs, {}, false, in);
  EXPECT_TRUE(p.link_ok());
  EXPECT_FALSE(in.arm_request);
  EXPECT_TRUE(in.disarm_request);
  p.apply(frame(20 * kMs, true, true, true), 22 * kMs, {}, false, in);
  EXPECT_TRUE(in.arm_request);
  EXPECT_FALSE(in.disarm_request);
  EXPECT_TRUE(in.engage_request);
  EXPECT_TRUE(in.land_request);
  EXPECT_FALSE(in.pilot_override);
  EXPECT_EQ(p.stats().frames, 2u);
}

TEST(PilotInput, StickWidthsInvertTheStickMapper) {
  PpmConfig ppm = default_ppm_config();
  ppm.channels[1].reversed = true;  // elevator reversed
  PilotInterpreter p(PilotConfig{}, ppm);
  EXPECT_NEAR(p.stick_from_width(0, 2000.0), 1.0, 1e-12);
  EXPECT_NEAR(p.stick_from_width(0, 1250.0), -0.5, 1e-12);
  EXPECT_NEAR(p.stick_from_width(1, 1250.0), 0.5, 1e-12);  // reversed
  EXPECT_NEAR(p.stick_from_width(2, 1000.0), 0.0, 1e-12);  // collective 0 at the low end
  EXPECT_NEAR(p.stick_from_width(2, 1750.0), 0.75, 1e-12);
}

TEST(PilotInput, OverrideWhenTheSticksDifferFromTheCommandForLongEnough) {
  PilotInterpreter p(PilotConfig{}, default_ppm_config());
  const StickCommand sent{0.5, 0.1, -0.3, 0.0};  // roll 0.1 → 1550 µs, pitch -0.3 → 1350 µs
  FlightInputs in;
  std::int64_t t = 0;
  // The receiver shows what deckhand sent (the pilot holds the trainer switch): no override.
  for (int k = 0; k < 50; ++k) {
    t += 14 * kMs;
    p.apply(frame(t, true, true, false, 1550, 1350, 1500, 1500), t + kMs, sent, true, in);
    EXPECT_FALSE(in.pilot_override);
  }
  // The pilot lets go of the trainer: the receiver shows the pilot's own sticks (centred here,
  // 0.3 off in pitch): an override once it lasts override_time_s (0.2 s).
  int steps_to_override = 0;
  while (!in.pilot_override && steps_to_override < 100) {
    t += 14 * kMs;
    p.apply(frame(t, true, true, false), t + kMs, sent, true, in);
    ++steps_to_override;
  }
  EXPECT_TRUE(in.pilot_override);
  EXPECT_GE(steps_to_override * 14, 200);
  EXPECT_LE(steps_to_override * 14, 230);
  EXPECT_EQ(p.stats().overrides, 1u);
  // Not commanding (STANDBY): the same sticks are no override.
  t += 14 * kMs;
  p.apply(frame(t, true, true, false), t + kMs, sent, false, in);
  EXPECT_FALSE(in.pilot_override);
}

TEST(PilotInput, ALostLinkHoldsTheLastSwitchesAndNeverOverrides) {
  PilotInterpreter p(PilotConfig{}, default_ppm_config());
  FlightInputs in;
  p.apply(frame(10 * kMs, true, true, false), 11 * kMs, {}, true, in);
  ASSERT_TRUE(p.link_ok());
  // No frame for longer than timeout_ms (200 ms): lost, the switches held, no disarm.
  p.apply(frame(10 * kMs, false, false, false), 300 * kMs, {}, true, in);
  EXPECT_FALSE(p.link_ok());
  EXPECT_TRUE(in.arm_request);
  EXPECT_TRUE(in.engage_request);
  EXPECT_FALSE(in.disarm_request);
  EXPECT_FALSE(in.pilot_override);
  EXPECT_EQ(p.stats().link_losses, 1u);
  // The receiver's own failsafe flag: lost as well, whatever the channels say.
  PilotFrame fs = frame(400 * kMs, false, false, false, 1000, 1000, 1000, 1000);
  fs.failsafe = true;
  p.apply(fs, 401 * kMs, {}, true, in);
  EXPECT_FALSE(p.link_ok());
  EXPECT_TRUE(in.engage_request);
  EXPECT_FALSE(in.pilot_override);
  // Back: the switches as they are now.
  p.apply(frame(500 * kMs, true, false, false), 501 * kMs, {}, false, in);
  EXPECT_TRUE(p.link_ok());
  EXPECT_FALSE(in.engage_request);
}

}  // namespace
}  // namespace deckhand::flight
