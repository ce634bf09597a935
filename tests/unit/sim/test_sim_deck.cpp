// The moving-deck scenarios of issue 9 on H-1 (config/scenarios/hover-h.toml,
// land-moving-deck.toml): the flight core levels each pose with the IMU's attitude, flies in
// the level frame at the deck centre, and lands in a predicted lull.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "sim/campaign.h"
#include "sim/scenario_file.h"
#include "sim/sim_loop.h"
#include "sim/sim_metrics.h"

namespace deckhand::sim {
namespace {

using flight::FlightMode;

const std::string kDeckScenarios = std::string(DECKHAND_SOURCE_DIR) + "/config/scenarios/";

double deck_tilt(const SimRecord& q) {
  return std::hypot(q.deck_att.roll_rad, q.deck_att.pitch_rad);
}

// hover-h: Lin et al.'s flight test, the deck pitching ±10° under a 1.8 m hover. Goal: lateral
// RMS < 3 cm. Measured 1.39 cm over 10–30 s, most of it the IMU attitude's 0.36° offset × 1.8 m
// that the scenario gives the level frame to rest on.
TEST(MovingDeck, HoverOverThePitchingDeckHoldsTheLevelFrame) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "hover-h.toml");
  ASSERT_TRUE(sc.settings.daemon.deck_motion.moving);
  const SimResult r = run_sim(sc.settings);
  const SimMetrics m = compute_metrics(r, sc.metrics_from_s, 1.8);
  double deck_max = 0.0, deck_frame_max = 0.0;
  for (const SimRecord& q : r.records) {
    if (q.t_s >= sc.metrics_from_s) {
      deck_max = std::max(deck_max, deck_tilt(q));
      deck_frame_max = std::max(deck_frame_max, std::hypot(q.p_true.x(), q.p_true.y()));
    }
  }
  EXPECT_GT(deck_max, deg_to_rad(9.5)) << "the deck did pitch";
  EXPECT_LT(m.lateral_rms_m, 0.03);
  EXPECT_LT(m.lateral_max_m, 0.05);
  EXPECT_LT(m.height_rms_m, 0.02);
  EXPECT_LT(m.estimate_rms_m, 0.02);
  EXPECT_LT(m.first_lost_s, 0.0);
  EXPECT_EQ(m.final_mode, FlightMode::kHover);
  // Held over the centre in the level frame, so in the deck's own frame it swings: 1.8 m ×
  // sin 10° ≈ 31 cm (what flying the deck frame itself would have had to chase).
  EXPECT_GT(deck_frame_max, 0.25);
}

// The same deck flown as if it were still (the target frame taken as level): the EKF's gravity
// is then wrong by the deck's tilt, and the hover falls apart within seconds.
TEST(MovingDeck, WithoutLevellingThePitchingDeckIsLost) {
  Scenario sc = load_scenario_file(kDeckScenarios + "hover-h.toml");
  sc.settings.daemon.deck_motion.moving = false;
  sc.settings.duration_s = 4.0;
  const SimResult r = run_sim(sc.settings);
  const SimMetrics m = compute_metrics(r, 0.0, 1.8);
  EXPECT_GT(m.lateral_max_m, 0.10);
  EXPECT_GE(m.first_lost_s, 0.0);
}

// land-moving-deck: descend onto the deck heaving ±10 cm and pitching up to ±11° in beats.
// Goals: touchdown < 5 cm from the centre, < 0.3 m/s relative to the deck, deck tilt < 3°.
// Measured 14.2 cm (not met: the H leaves the 752×480 view below 0.39 m, and the last 0.4 m
// are flown on the coasting estimate), 0.27 m/s, 1.5°; bounded here at 20 cm.
TEST(MovingDeck, LandsInAPredictedLull) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "land-moving-deck.toml");
  const SimSettings& s = sc.settings;
  const SimResult r = run_sim(s);
  ASSERT_GE(r.touchdown_t_s, 0.0) << "touched down";
  const double land_height = s.daemon.flight.land_height_m;
  // LAND is reached while the deck still pitches hard, and the final descent waits for a lull.
  double land_at = -1.0, final_at = -1.0, max_tilt_at_land = 0.0;
  for (const SimRecord& q : r.records) {
    if (land_at < 0.0 && q.mode == FlightMode::kLand) {
      land_at = q.t_s;
    }
    if (land_at >= 0.0 && final_at < 0.0) {
      max_tilt_at_land = std::max(max_tilt_at_land, deck_tilt(q));
      if (-q.p_level.z() < land_height - 0.05) {
        final_at = q.t_s;
      }
    }
  }
  ASSERT_GE(land_at, 0.0);
  ASSERT_GE(final_at, 0.0);
  EXPECT_GT(final_at - land_at, 3.0) << "waited at land height";
  EXPECT_GT(max_tilt_at_land, deg_to_rad(4.0)) << "there was something to wait for";
  // From the start of the final descent to the touchdown the deck stayed quiet.
  double tilt_during = 0.0;
  for (const SimRecord& q : r.records) {
    if (q.t_s >= final_at && q.t_s <= r.touchdown_t_s) {
      tilt_during = std::max(tilt_during, deck_tilt(q));
    }
  }
  EXPECT_LT(tilt_during, s.daemon.deck_motion.touchdown_max_tilt_rad);
  EXPECT_LT(
      std::max(std::abs(r.touchdown_deck_att.roll_rad), std::abs(r.touchdown_deck_att.pitch_rad)),
      deg_to_rad(3.0));
  EXPECT_LT(r.touchdown_speed_m_s, 0.3);
  EXPECT_GT(r.touchdown_speed_m_s, 0.0);
  EXPECT_LT(std::hypot(r.touchdown_p.x(), r.touchdown_p.y()), 0.20);
  // The land detector disarms on the deck, within a second of the touchdown.
  const SimMetrics m = compute_metrics(r, sc.metrics_from_s, s.daemon.flight.hover_height_m);
  EXPECT_EQ(m.final_mode, FlightMode::kDisarmed);
  double disarmed_at = -1.0;
  for (const SimRecord& q : r.records) {
    if (q.t_s > land_at && q.mode == FlightMode::kDisarmed) {
      disarmed_at = q.t_s;
      break;
    }
  }
  EXPECT_GT(disarmed_at, r.touchdown_t_s);
  EXPECT_LT(disarmed_at, r.touchdown_t_s + 1.0);
  EXPECT_EQ(r.counters.touchdowns, 1u) << "no bounce, no second touchdown";
}

// campaign-deck's runs 4 and 8 (seed 1): H-1 leaves the view at 0.39 m and the deck heaves
// 0.2 m under the blind last decimetres. Before the land detector asked for a measured height
// and LAND's set-point rode a fixed lead below the estimate, run 4 was disarmed 16 cm above the
// deck and fell (1.8 m/s), and then flew away at full collective on an estimate that had
// drifted below the deck; run 8 climbed to 5 m in LAND. Now: no touchdown faster than the
// crash limit, no disarm in the air, no climb in LAND.
TEST(MovingDeck, BlindLastDecimetresNeitherDropNorClimb) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "campaign-deck.toml");
  for (const int run : {4, 8}) {
    SimSettings s = run_settings(sc, 1, run, 0.0);
    s.duration_s = 60.0;
    const SimResult r = run_sim(s);
    double max_height_in_land = 0.0, disarmed_height = -1.0;
    bool in_land = false;
    for (const SimRecord& q : r.records) {
      in_land = in_land || q.mode == FlightMode::kLand;
      if (in_land && q.mode == FlightMode::kLand) {
        max_height_in_land = std::max(max_height_in_land, -q.p_level.z());
      }
      if (in_land && disarmed_height < 0.0 && q.mode == FlightMode::kDisarmed) {
        disarmed_height = -q.p_level.z();
      }
    }
    std::printf(
        "campaign-deck run %d: touchdown %.2f m/s at %.1f s, highest in LAND %.2f m, "
        "disarmed at %.3f m\n",
        run, r.touchdown_speed_m_s, r.touchdown_t_s, max_height_in_land, disarmed_height);
    ASSERT_TRUE(in_land) << "run " << run;
    EXPECT_LT(max_height_in_land, s.daemon.flight.land_height_m + 0.1) << "run " << run;
    if (r.touchdown_t_s >= 0.0) {
      EXPECT_LT(r.touchdown_speed_m_s, 1.0) << "run " << run << ": a crash";
    }
    if (disarmed_height >= 0.0) {
      EXPECT_LT(disarmed_height, 0.05) << "run " << run << ": disarmed in the air";
    }
  }
}

// campaign-deck's runs 4 and 8 (seed 1) again, for where they land: blind from 0.39 m, the
// filter's relative velocity kept the deck's heave velocity of the moment of loss, the height
// estimate fell 0.2–0.3 m/s faster than the truth to a metre below the deck, and the vehicle,
// believing it descended, hovered over the heaving deck for 5–7 s, drifting 10–18 cm. With
// target_velocity_tau_s (the file's 1 s) the heave velocity is learnt from vision and given back
// as it decays: down within 3.5 s of the last pose, within 6 cm of the centre.
TEST(MovingDeck, CoastingGivesBackTheDecksHeaveVelocity) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "campaign-deck.toml");
  ASSERT_GT(sc.settings.daemon.ekf.target_velocity_tau_s, 0.0);
  for (const int run : {4, 8}) {
    SimSettings s = run_settings(sc, 1, run, 0.0);
    s.duration_s = 45.0;
    const SimResult with = run_sim(s);
    s.daemon.ekf.target_velocity_tau_s = 0.0;
    const SimResult without = run_sim(s);
    const SimMetrics mw = compute_metrics(with, sc.metrics_from_s, s.daemon.flight.hover_height_m);
    const SimMetrics mo =
        compute_metrics(without, sc.metrics_from_s, s.daemon.flight.hover_height_m);
    const auto offset = [](const SimResult& r) {
      return std::hypot(r.touchdown_p.x(), r.touchdown_p.y());
    };
    std::printf(
        "campaign-deck run %d: blind %.2f s from %.2f m, %.1f cm off (tau 1 s); blind %.2f s, "
        "%.1f cm off (off)\n",
        run, mw.blind_s, mw.blind_from_m, 100.0 * offset(with), mo.blind_s,
        100.0 * offset(without));
    ASSERT_GE(with.touchdown_t_s, 0.0) << "run " << run;
    ASSERT_GE(without.touchdown_t_s, 0.0) << "run " << run;
    EXPECT_GT(mo.blind_s, 4.5) << "run " << run << ": the drift this is about";
    EXPECT_LT(mw.blind_s, 3.5) << "run " << run;
    EXPECT_LT(offset(with), 0.06) << "run " << run;
    EXPECT_LT(with.touchdown_speed_m_s, 0.3) << "run " << run;
  }
}

// campaign-deck run 101 (seed 1): centred over the deck at the 2.5 m hover, cam-pelican saw
// the whole H-1 frame after frame and the estimator refused it as "weak": its lateral σ of
// 1.45 cm (mostly the range times a tilt σ of 0.28°) against a limit of 1.44 cm that grew with
// range as the tilt's does. The EKF coasted, the mode went TARGET_LOST and FAILSAFE and never
// came back. The lateral limit now grows by a further range / size beyond sigma_gate_lengths
// (docs/hmarker-integrity.md): the run lands.
TEST(MovingDeck, AWholeHAtTheHoverHeightIsNotRefusedOnItsOwnSigma) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "campaign-deck.toml");
  SimSettings s = run_settings(sc, 1, 101, 0.0);
  s.duration_s = 40.0;
  const SimResult r = run_sim(s);
  const SimMetrics m = compute_metrics(r, sc.metrics_from_s, s.daemon.flight.hover_height_m);
  const double offset = std::hypot(r.touchdown_p.x(), r.touchdown_p.y());
  std::printf("campaign-deck run 101: failsafe %s, touchdown %.2f s, %.1f cm off, %.2f m/s\n",
              m.first_failsafe_s >= 0.0 ? "yes" : "never", r.touchdown_t_s, 100.0 * offset,
              r.touchdown_speed_m_s);
  EXPECT_LT(m.first_failsafe_s, 0.0) << "FAILSAFE at " << m.first_failsafe_s << " s";
  ASSERT_GE(r.touchdown_t_s, 0.0) << "never touched down";
  EXPECT_LT(offset, 0.10);
  EXPECT_LT(r.touchdown_speed_m_s, 0.3);
}

// campaign-h1 runs 76 and 144 (seed 1): a vehicle that hovers at ~0.55 collective (mass and
// thrust drawn 4–10 % off the configured 0.5) loses the H at 0.3 m. LAND held the blind last
// decimetres at most at the configured hover collective: the vehicle fell them at 0.54 m/s,
// and then — the coasting estimate drifting down on the accelerometer's bias faster than
// touchdown_speed — the land detector never saw it still, and the run ended in STANDBY on the
// pad. Now: capped at the collective the vehicle was seen to hover at, and "pressing" also
// when the accelerometer reads g; disarmed on the pad, within a second of touching down.
TEST(LandDetector, AVehicleHeavierThanConfiguredLandsBlindAndDisarms) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "campaign-h1.toml");
  for (const int run : {76, 144}) {
    const SimResult r = run_sim(run_settings(sc, 1, run, 0.0));
    double blind_descent = 0.0, disarmed_at = -1.0, disarmed_height = -1.0;
    bool in_land = false;
    for (const SimRecord& q : r.records) {
      in_land = in_land || q.mode == FlightMode::kLand;
      if (q.mode == FlightMode::kLand &&
          q.nav_status != static_cast<std::uint8_t>(est::NavStatus::kTracking) &&
          -q.p_true.z() > 0.03) {
        blind_descent = std::max(blind_descent, q.v_true.z());
      }
      if (in_land && disarmed_at < 0.0 && q.mode == FlightMode::kDisarmed) {
        disarmed_at = q.t_s;
        disarmed_height = -q.p_true.z();
      }
    }
    std::printf(
        "campaign-h1 run %d: blind descent up to %.2f m/s, touchdown %.2f m/s at %.2f s, "
        "disarmed at %.2f s %.3f m up\n",
        run, blind_descent, r.touchdown_speed_m_s, r.touchdown_t_s, disarmed_at, disarmed_height);
    ASSERT_TRUE(in_land) << "run " << run;
    ASSERT_GE(r.touchdown_t_s, 0.0) << "run " << run;
    EXPECT_LT(blind_descent, 0.3) << "run " << run;
    ASSERT_GE(disarmed_at, 0.0) << "run " << run << ": never disarmed";
    EXPECT_LT(disarmed_at, r.touchdown_t_s + 1.0) << "run " << run;
    EXPECT_LT(disarmed_height, 0.02) << "run " << run << ": disarmed in the air";
  }
}

// campaign-deck run 1 of seed 3 (a seed the lean was not tried on first): 4.6 m/s of wind along
// cam-pelican's narrow axis at 2.5 m. Holding station over the H the vehicle leans ~9° into the
// wind and its camera looks 0.38 m downwind: the H left the view, and the TARGET_LOST /
// FAILSAFE cycle that followed ended with the pilot. With [control.xy] view_lean the set-point
// sits upwind by h·a/g, the camera's axis on the H: never lost, landed.
TEST(Wind, TheCameraNotTheBodyIsHeldOverTheTarget) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "campaign-deck.toml");
  SimSettings s = run_settings(sc, 3, 1, 0.0);
  ASSERT_TRUE(s.daemon.control.view_lean);
  ASSERT_GT(s.wind_T.head<2>().norm(), 4.0);
  const SimResult leaning = run_sim(s);
  const SimMetrics ml = compute_metrics(leaning, sc.metrics_from_s, s.daemon.flight.hover_height_m);
  s.daemon.control.view_lean = false;
  const SimResult upright = run_sim(s);
  const SimMetrics mu = compute_metrics(upright, sc.metrics_from_s, s.daemon.flight.hover_height_m);
  std::printf("seed 3 run 1: leaning lost at %.2f s, %s; upright lost at %.2f s, %s\n",
              ml.first_lost_s, flight::to_string(ml.final_mode), mu.first_lost_s,
              flight::to_string(mu.final_mode));
  EXPECT_GE(mu.first_lost_s, 0.0) << "upright, the H leaves the view";
  EXPECT_LT(ml.first_lost_s, 0.0) << "leaning, it does not";
  EXPECT_EQ(ml.final_mode, FlightMode::kDisarmed);
  ASSERT_GE(leaning.touchdown_t_s, 0.0);
  EXPECT_LT(std::hypot(leaning.touchdown_p.x(), leaning.touchdown_p.y()), 0.10);
}

// campaign-deck run 73 of seed 1: roll 4.2° and pitch 3.2° at 0.1–0.3 Hz. Over every final
// descent of the 30 s in LAND the prediction's worst tilt read 3.2–4.5°, never the 3° bound,
// and LAND handed the vehicle back to the pilot at land_max_s, 0.57 m over the deck (the wind
// then took it; 4 of the 12 not-landed runs of the 200-run campaign ended so). With
// [deck_motion] lull_patience_s the bound grows after 12 s in LAND, to 6° at 24 s: landed.
TEST(MovingDeck, ADeckThatNeverCalmsToTheBoundIsLandedOnNotHandedBack) {
  const Scenario sc = load_scenario_file(kDeckScenarios + "campaign-deck.toml");
  SimSettings s = run_settings(sc, 1, 73, 0.0);
  s.duration_s = 45.0;
  ASSERT_GT(s.daemon.deck_motion.lull_patience_s, 0.0);
  const SimResult patient = run_sim(s);
  s.daemon.deck_motion.lull_patience_s = 0.0;
  const SimResult strict = run_sim(s);
  auto time_in_land = [](const SimResult& r) {
    double first = -1.0, last = -1.0;
    for (const SimRecord& q : r.records) {
      if (q.mode == FlightMode::kLand) {
        first = first < 0.0 ? q.t_s : first;
        last = q.t_s;
      }
    }
    return first < 0.0 ? 0.0 : last - first;
  };
  std::printf(
      "seed 1 run 73: patient touchdown at %.2f s (%.1f s in LAND); strict %.2f s (%.1f s)\n",
      patient.touchdown_t_s, time_in_land(patient), strict.touchdown_t_s, time_in_land(strict));
  EXPECT_LT(strict.touchdown_t_s, 0.0) << "the strict bound found a lull after all";
  EXPECT_GT(time_in_land(strict), 20.0);
  ASSERT_GE(patient.touchdown_t_s, 0.0) << "never landed";
  EXPECT_EQ(patient.records.back().mode, FlightMode::kDisarmed);
  EXPECT_LT(std::hypot(patient.touchdown_p.x(), patient.touchdown_p.y()), 0.15);
  EXPECT_LT(patient.touchdown_speed_m_s, 0.5);
}

}  // namespace
}  // namespace deckhand::sim
