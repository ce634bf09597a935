#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "core/alloc_counter.h"
#include "flight/flight_modes.h"

namespace deckhand::flight {
namespace {

using M = FlightMode;
using E = FlightEvent;

// The expected table, written out independently of kTransitions: every (mode, event) pair not
// listed must leave the mode unchanged.
const std::map<std::pair<M, E>, M>& expected() {
  static const std::map<std::pair<M, E>, M> t = [] {
    std::map<std::pair<M, E>, M> m;
    const M armed[] = {M::kStandby, M::kAcquire,    M::kHover,   M::kDescend,
                       M::kLand,    M::kTargetLost, M::kFailsafe};
    for (M a : armed) {
      m[{a, E::kDisarmRequest}] = M::kDisarmed;
      if (a != M::kStandby) {
        m[{a, E::kPilotOverride}] = M::kStandby;
        m[{a, E::kEngageReleased}] = M::kStandby;
        m[{a, E::kImuLost}] = M::kStandby;
      }
    }
    m[{M::kDisarmed, E::kArmRequest}] = M::kStandby;
    m[{M::kStandby, E::kEngageRequest}] = M::kAcquire;
    m[{M::kAcquire, E::kTargetLocked}] = M::kHover;
    m[{M::kAcquire, E::kAcquireTimeout}] = M::kStandby;
    m[{M::kHover, E::kLandRequest}] = M::kDescend;
    m[{M::kHover, E::kTargetLost}] = M::kTargetLost;
    m[{M::kDescend, E::kTargetLost}] = M::kTargetLost;
    m[{M::kDescend, E::kLandHeightReached}] = M::kLand;
    m[{M::kDescend, E::kDeckTakeover}] = M::kLand;
    m[{M::kLand, E::kTouchdown}] = M::kDisarmed;
    m[{M::kLand, E::kLandTimeout}] = M::kStandby;
    m[{M::kTargetLost, E::kTargetLocked}] = M::kHover;
    m[{M::kTargetLost, E::kCoastTimeoutHold}] = M::kFailsafe;
    m[{M::kTargetLost, E::kCoastTimeoutPilot}] = M::kStandby;
    m[{M::kFailsafe, E::kTargetLocked}] = M::kHover;
    m[{M::kFailsafe, E::kFailsafeTimeout}] = M::kStandby;
    return m;
  }();
  return t;
}

TEST(FlightModes, EveryModeEventPairFollowsTheTable) {
  int transitions = 0;
  for (int mi = 0; mi < kFlightModeCount; ++mi) {
    for (int ei = 0; ei < kFlightEventCount; ++ei) {
      const M from = static_cast<M>(mi);
      const E e = static_cast<E>(ei);
      FlightModeMachine fm(FlightConfig{}, true, nullptr, from);
      const bool changed = fm.apply(e, 1000);
      const auto it = expected().find({from, e});
      const M want = it == expected().end() ? from : it->second;
      EXPECT_EQ(fm.mode(), want) << to_string(from) << " + " << to_string(e);
      EXPECT_EQ(changed, it != expected().end()) << to_string(from) << " + " << to_string(e);
      if (changed) {
        ++transitions;
        EXPECT_EQ(fm.last_transition().from, from);
        EXPECT_EQ(fm.last_transition().event, e);
        EXPECT_GT(std::string(fm.last_transition().reason).size(), 3u);
        EXPECT_EQ(fm.last_transition().t_ns, 1000);
      }
    }
  }
  std::size_t n = 0;
  transition_table(n);
  EXPECT_EQ(static_cast<std::size_t>(transitions), n);
  EXPECT_EQ(n, expected().size());
}

est::NavState tracking_nav(std::int64_t t_ns, double height_m) {
  est::NavState n;
  n.t_ns = t_ns;
  n.status = est::NavStatus::kTracking;
  n.t_last_vision_ns = t_ns;
  n.p_TB = Vec3(0.0, 0.0, -height_m);
  n.sigma_p_m = Vec3::Constant(0.01);
  return n;
}

constexpr std::int64_t kStep = 5'000'000;  // 200 Hz

// Steps `fm` engaged at 200 Hz for `s` seconds, with or without vision fixes.
auto vision_gaps(FlightModeMachine& fm, est::NavState& nav) {
  return [&fm, &nav, t = std::int64_t{0}](double s, bool vision) mutable {
    FlightInputs in;
    in.engage_request = true;
    for (int k = 0; k < static_cast<int>(s * 200); ++k) {
      t += kStep;
      in.t_ns = nav.t_ns = t;
      if (vision) {
        nav.t_last_vision_ns = t;
      }
      fm.step(in, nav);
    }
  };
}

class Scenario : public ::testing::Test {
 protected:
  void run_for(double seconds, const std::function<void(FlightInputs&, est::NavState&)>& f) {
    const auto n = static_cast<std::int64_t>(seconds * 200.0);
    for (std::int64_t k = 0; k < n; ++k) {
      t_ += kStep;
      in_.t_ns = t_;
      est::NavState nav = nav_;
      nav.t_ns = t_;
      if (nav.status == est::NavStatus::kTracking) {
        nav.t_last_vision_ns = t_;
      }
      f(in_, nav);
      fm_.step(in_, nav);
    }
  }
  void run_for(double seconds) {
    run_for(seconds, [](FlightInputs&, est::NavState&) {});
  }

  FlightConfig config_;
  FlightModeMachine fm_{config_, false};
  FlightInputs in_;
  est::NavState nav_ = tracking_nav(0, 0.6);
  std::int64_t t_ = 0;
};

TEST_F(Scenario, RefusesToArmWithoutRealtimeUnlessBenchMode) {
  in_.arm_request = true;
  in_.realtime_ok = false;
  run_for(0.5);
  EXPECT_EQ(fm_.mode(), M::kDisarmed);
  EXPECT_EQ(fm_.arm_refusals(), 1u);  // once per request, not once per step
  in_.realtime_ok = true;
  run_for(0.1);
  EXPECT_EQ(fm_.mode(), M::kDisarmed);  // a switch left on does not arm later by itself
  in_.arm_request = false;
  run_for(0.01);
  in_.arm_request = true;
  run_for(0.01);
  EXPECT_EQ(fm_.mode(), M::kStandby);

  FlightModeMachine bench(config_, true);
  FlightInputs in;
  in.arm_request = true;
  in.t_ns = 5;
  EXPECT_TRUE(bench.step(in, nav_));
  EXPECT_EQ(bench.mode(), M::kStandby);
  EXPECT_EQ(bench.arm_refusals(), 0u);
}

TEST_F(Scenario, FullLandingSequence) {
  in_.realtime_ok = true;
  in_.arm_request = true;
  run_for(0.1);
  ASSERT_EQ(fm_.mode(), M::kStandby);
  in_.engage_request = true;
  run_for(0.1);
  ASSERT_EQ(fm_.mode(), M::kAcquire);
  run_for(config_.lock_time_s + 0.1);
  ASSERT_EQ(fm_.mode(), M::kHover);
  in_.land_request = true;
  double height = 0.6;
  run_for(5.0, [&](FlightInputs&, est::NavState& n) {
    height = std::max(0.0, height - 0.15 / 200.0);
    n.p_TB(2) = -height;
    nav_.p_TB(2) = -height;
  });
  EXPECT_EQ(fm_.mode(), M::kLand);
  run_for(1.0, [&](FlightInputs& in, est::NavState&) { in.touchdown = true; });
  EXPECT_EQ(fm_.mode(), M::kDisarmed);
  // The history tells the story, each step with its reason.
  const char* want[] = {"armed",          "engage requested",    "target locked",
                        "land requested", "land height reached", "touchdown"};
  ASSERT_EQ(fm_.history_size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_STREQ(fm_.history(i).reason, want[i]) << i;
  }
}

TEST_F(Scenario, LostCoastsThenFailsafeThenReacquires) {
  FlightModeMachine fm(config_, true, nullptr, M::kHover);
  est::NavState nav = tracking_nav(0, 0.6);
  auto advance = vision_gaps(fm, nav);
  advance(config_.lost_after_s - 0.05, false);
  EXPECT_EQ(fm.mode(), M::kHover);  // a short gap is coasted through silently
  advance(0.1, false);
  EXPECT_EQ(fm.mode(), M::kTargetLost);
  advance(config_.coast_time_s - 0.1, false);
  EXPECT_EQ(fm.mode(), M::kTargetLost);
  advance(0.2, false);
  EXPECT_EQ(fm.mode(), M::kFailsafe);
  advance(config_.lock_time_s + 0.05, true);
  EXPECT_EQ(fm.mode(), M::kHover);
  EXPECT_STREQ(fm.last_transition().reason, "target reacquired");
}

// Vision back before the coast time is up: the reacquisition gets lock_time_s to confirm, so a
// one-second occlusion ends in HOVER, not in the failsafe — but a fix that never locks (here
// too uncertain) does not hold off the failsafe past coast + lock time.
TEST_F(Scenario, ReacquisitionBegunWhileCoastingLocksBeforeTheFailsafe) {
  FlightModeMachine fm(config_, true, nullptr, M::kHover);
  est::NavState nav = tracking_nav(0, 0.6);
  auto advance = vision_gaps(fm, nav);
  advance(config_.lost_after_s + 0.05, false);
  ASSERT_EQ(fm.mode(), M::kTargetLost);
  advance(config_.coast_time_s - 0.2, false);  // vision back 0.15 s before the coast time ends
  advance(config_.lock_time_s + 0.05, true);
  EXPECT_EQ(fm.mode(), M::kHover);
  EXPECT_STREQ(fm.last_transition().reason, "target reacquired");

  advance(config_.lost_after_s + 0.05, false);
  ASSERT_EQ(fm.mode(), M::kTargetLost);
  nav.sigma_p_m.setConstant(10.0 * config_.lock_sigma_m);  // tracked, never confident
  advance(config_.coast_time_s - 0.2, false);
  advance(config_.lock_time_s + 0.3, true);
  EXPECT_EQ(fm.mode(), M::kFailsafe);
}

// The IMU going quiet while deckhand flies hands the vehicle back to the pilot at once (there is
// no attitude or prediction to coast on), and engaging is refused until samples come again.
TEST_F(Scenario, ImuLostHandsBackToThePilotAndBlocksEngaging) {
  in_.realtime_ok = true;
  in_.arm_request = true;
  run_for(0.1);
  in_.engage_request = true;
  run_for(config_.lock_time_s + 0.2);
  ASSERT_EQ(fm_.mode(), M::kHover);
  // Samples stop: the age grows step by step.
  std::int64_t age = 0;
  run_for(config_.imu_lost_after_s - 0.02, [&](FlightInputs& in, est::NavState&) {
    age += kStep;
    in.imu_age_ns = age;
  });
  EXPECT_EQ(fm_.mode(), M::kHover) << "a gap shorter than imu_lost_after_s is ridden through";
  run_for(0.05, [&](FlightInputs& in, est::NavState&) {
    age += kStep;
    in.imu_age_ns = age;
  });
  EXPECT_EQ(fm_.mode(), M::kStandby);
  EXPECT_EQ(fm_.last_transition().event, E::kImuLost);
  EXPECT_STREQ(fm_.last_transition().reason, "IMU lost: pilot has control");
  // The pilot cycles the engage switch while the IMU is still quiet: refused.
  in_.engage_request = false;
  run_for(0.05, [&](FlightInputs& in, est::NavState&) { in.imu_age_ns = age += kStep; });
  in_.engage_request = true;
  run_for(0.05, [&](FlightInputs& in, est::NavState&) { in.imu_age_ns = age += kStep; });
  EXPECT_EQ(fm_.mode(), M::kStandby);
  // Samples are back; a new rising edge engages.
  in_.imu_age_ns = 0;
  in_.engage_request = false;
  run_for(0.05);
  in_.engage_request = true;
  const std::uint64_t before = fm_.transitions();
  run_for(0.05);
  ASSERT_GT(fm_.transitions(), before);
  EXPECT_STREQ(fm_.history(fm_.history_size() - (fm_.transitions() - before)).reason,
               "engage requested");
  EXPECT_NE(fm_.mode(), M::kStandby);
}

// Issue 11: close to the deck the H leaves the view; with the range camera's plane fresh the
// descent goes on to LAND instead of coasting into a failsafe — and only then.
TEST_F(Scenario, MarkerLostNearTheDeckLandsOnTheDeckPlane) {
  struct Case {
    double height_m;
    bool deck_planes;
    M want;
  };
  const Case cases[] = {
      {0.8, true, M::kLand},         // below deck_takeover_height_m (1.0), planes arriving
      {0.8, false, M::kTargetLost},  // no range camera: the usual loss
      {1.4, true, M::kTargetLost},   // too high for the plane to stand in for the marker
  };
  for (const Case& c : cases) {
    FlightModeMachine fm(config_, true, nullptr, M::kDescend);
    FlightInputs in;
    in.engage_request = true;
    in.t_ns = kStep;
    fm.step(in, tracking_nav(kStep, c.height_m));  // the switch was already on
    est::NavState nav = tracking_nav(kStep, c.height_m);
    for (int k = 2; k < 200 && fm.mode() == M::kDescend; ++k) {
      in.t_ns = nav.t_ns = k * kStep;
      if (c.deck_planes && k % 4 == 0) {
        nav.t_last_deck_ns = nav.t_ns - 30'000'000;  // 50 Hz, 30 ms old
      }
      fm.step(in, nav);
    }
    EXPECT_EQ(fm.mode(), c.want) << c.height_m << " m, planes " << c.deck_planes;
    if (c.want == M::kLand) {
      EXPECT_EQ(fm.last_transition().event, E::kDeckTakeover);
      EXPECT_STREQ(fm.last_transition().reason,
                   "marker lost near the deck: landing on the range camera's deck plane");
    }
  }
  // Planes that stopped before the marker was lost do not count.
  FlightModeMachine fm(config_, true, nullptr, M::kDescend);
  FlightInputs in;
  in.engage_request = true;
  est::NavState nav = tracking_nav(kStep, 0.8);
  nav.t_last_deck_ns = 0;
  for (int k = 1; k < 200 && fm.mode() == M::kDescend; ++k) {
    in.t_ns = nav.t_ns = k * kStep;
    fm.step(in, nav);
  }
  EXPECT_EQ(fm.mode(), M::kTargetLost);
}

TEST_F(Scenario, FailsafePilotHandsBack) {
  config_.failsafe = FailsafeAction::kPilot;
  FlightModeMachine fm(config_, true, nullptr, M::kDescend);
  FlightInputs in;
  in.engage_request = true;
  in.t_ns = kStep;
  fm.step(in, tracking_nav(kStep, 0.5));  // the switch was already on when DESCEND began
  est::NavState nav = tracking_nav(0, 0.5);
  for (int k = 1; k < 400; ++k) {
    in.t_ns = nav.t_ns = k * kStep;
    fm.step(in, nav);
  }
  EXPECT_EQ(fm.mode(), M::kStandby);
  EXPECT_STREQ(fm.last_transition().reason, "coast time over: pilot has control");
}

TEST_F(Scenario, PilotOverrideWinsOverEverythingButDisarm) {
  for (M start : {M::kAcquire, M::kHover, M::kDescend, M::kLand, M::kTargetLost, M::kFailsafe}) {
    FlightModeMachine fm(config_, true, nullptr, start);
    FlightInputs in;
    in.t_ns = kStep;
    in.engage_request = true;
    in.land_request = true;
    in.touchdown = true;
    in.pilot_override = true;
    fm.step(in, tracking_nav(kStep, 0.2));
    EXPECT_EQ(fm.mode(), M::kStandby) << to_string(start);
    EXPECT_EQ(fm.last_transition().event, E::kPilotOverride) << to_string(start);
    // The engage switch still on does not take control back.
    in.pilot_override = false;
    in.t_ns += kStep;
    fm.step(in, tracking_nav(in.t_ns, 0.2));
    EXPECT_EQ(fm.mode(), M::kStandby) << to_string(start);
    FlightModeMachine fm2(config_, true, nullptr, start);
    in.disarm_request = true;
    fm2.step(in, tracking_nav(kStep, 0.2));
    EXPECT_EQ(fm2.mode(), M::kDisarmed) << to_string(start);
  }
}

TEST_F(Scenario, TransitionsAreLoggedWithReasonsAndStepDoesNotAllocate) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  LogDrain drain(LogDrainOptions{}, f);
  LogChannel& ch = drain.make_channel("estimator");
  FlightModeMachine fm(config_, false, &ch);
  FlightInputs in;
  in.arm_request = true;
  est::NavState nav = tracking_nav(0, 0.6);
  {
    AllocationScope scope;
    for (int k = 1; k < 100; ++k) {
      in.t_ns = nav.t_ns = nav.t_last_vision_ns = k * kStep;
      in.realtime_ok = k > 50;
      in.arm_request = (k >= 10 && k < 20) || k > 55;  // refused, then accepted
      in.engage_request = k > 60;
      fm.step(in, nav);
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
  drain.drain();
  std::rewind(f);
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f) != nullptr) {
    text += buf;
  }
  std::fclose(f);
  EXPECT_NE(text.find("arming refused: no real-time scheduling"), std::string::npos) << text;
  EXPECT_NE(text.find("flight: DISARMED -> STANDBY (armed)"), std::string::npos) << text;
  EXPECT_NE(text.find("flight: STANDBY -> ACQUIRE (engage requested)"), std::string::npos) << text;
}

}  // namespace
}  // namespace deckhand::flight
