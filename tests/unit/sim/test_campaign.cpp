// Campaigns (issue 20): the Dryden gusts, the [dispersion] draws, percentiles, [goals] and the
// summary's formats. The campaigns themselves (runs of the loop) are in campaign_cli.cmake;
// single campaign runs that once failed are in test_sim_deck.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/campaign.h"
#include "sim/campaign_report.h"
#include "sim/dispersion.h"
#include "sim/goals.h"
#include "sim/gust_model.h"
#include "sim/number_text.h"
#include "sim/scenario_file.h"
#include "sim/sim_metrics.h"

namespace deckhand::sim {
namespace {

const std::string kSrc = DECKHAND_SOURCE_DIR;

struct Moments {
  Vec3 mean = Vec3::Zero(), var = Vec3::Zero();
};

Moments gust_moments(const GustParams& p, std::uint64_t seed, double seconds, double dt,
                     std::vector<double>* u = nullptr) {
  GustModel g(p, seed);
  const int n = static_cast<int>(seconds / dt);
  Vec3 s1 = Vec3::Zero(), s2 = Vec3::Zero();
  for (int k = 0; k < n; ++k) {
    const Vec3 v = g.step(dt);
    s1 += v;
    s2 += v.cwiseProduct(v);
    if (u != nullptr) {
      u->push_back(v.x());
    }
  }
  Moments m;
  m.mean = s1 / n;
  m.var = s2 / n - m.mean.cwiseProduct(m.mean);
  return m;
}

// MIL-HDBK-1797's low-altitude figures at 10 ft and W20 = 5 m/s: σ_w = 0.5 m/s, σ_u = σ_w /
// 0.185^0.4, L_w = 10 ft, L_u = 10 ft / 0.185^1.2.
TEST(Gusts, LowAltitudeParametersAreTheStandards) {
  const GustParams p = dryden_low_altitude(1.0, 5.0, 0.0, 1.0);  // below 10 ft: held at 10 ft
  EXPECT_NEAR(p.sigma_w_m_s, 0.5, 1e-12);
  EXPECT_NEAR(p.sigma_u_m_s, 0.5 / std::pow(0.177 + 0.00823, 0.4), 1e-9);
  EXPECT_NEAR(p.length_w_m, 3.048, 1e-9);
  EXPECT_NEAR(p.length_u_m, 3.048 / std::pow(0.177 + 0.00823, 1.2), 1e-9);
  EXPECT_DOUBLE_EQ(p.speed_m_s, 5.0);
  EXPECT_NEAR(dryden_low_altitude(1.0, 5.0, 0.0, 2.0).sigma_u_m_s, 2.0 * p.sigma_u_m_s, 1e-12);
  EXPECT_FALSE(dryden_low_altitude(1.0, 0.0, 0.0, 1.0).enabled()) << "calm air: no turbulence";
}

// The three channels have the stated σ (the second-order forms' variance worked out in
// gust_model.cpp) and u decorrelates as exp(−τ/τ_u).
TEST(Gusts, ChannelsHaveTheStatedSigmaAndCorrelationTime) {
  GustParams p;
  p.sigma_u_m_s = 1.0;
  p.sigma_v_m_s = 0.8;
  p.sigma_w_m_s = 0.5;
  p.length_u_m = 2.0;  // τ = L / V = 1 s for u at V = 2 m/s
  p.length_v_m = 2.0;
  p.length_w_m = 1.0;
  p.speed_m_s = 2.0;
  Vec3 var = Vec3::Zero();
  std::vector<double> u;
  constexpr int kSeeds = 8;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    var += gust_moments(p, seed, 400.0, 0.002, seed == 1 ? &u : nullptr).var / kSeeds;
  }
  EXPECT_NEAR(std::sqrt(var.x()), 1.0, 0.05);
  EXPECT_NEAR(std::sqrt(var.y()), 0.8, 0.04);
  EXPECT_NEAR(std::sqrt(var.z()), 0.5, 0.025);
  // Autocorrelation of u at lag τ_u = 1 s: e^-1 for the first-order Gauss–Markov process.
  const std::size_t lag = 500;
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k + lag < u.size(); ++k) {
    num += u[k] * u[k + lag];
    den += u[k] * u[k];
  }
  EXPECT_NEAR(num / den, std::exp(-1.0), 0.08);
}

TEST(Gusts, AlongAndAcrossTheMeanWind) {
  GustParams p;
  p.sigma_u_m_s = 1.0;  // along only
  p.length_u_m = 5.0;
  p.speed_m_s = 5.0;
  p.direction_rad = deg_to_rad(90.0);  // wind along +y
  const Moments m = gust_moments(p, 3, 100.0, 0.01);
  EXPECT_LT(m.var.x(), 1e-12);
  EXPECT_GT(m.var.y(), 0.3);
  EXPECT_EQ(m.var.z(), 0.0);
}

Scenario campaign_scenario(const char* name) {
  return load_scenario_file(kSrc + "/config/scenarios/" + name);
}

// Each run's draws come from (seed, index) alone, lie in the stated ranges, and differ between
// runs; the base settings are untouched where no dispersion is stated.
TEST(Dispersion, DrawsAreReproducibleAndInRange) {
  const Scenario sc = campaign_scenario("campaign-h1.toml");
  ASSERT_TRUE(sc.has_dispersion);
  const Dispersion& d = sc.dispersion;
  double spread_x = 0.0;
  for (int k = 0; k < 50; ++k) {
    DispersionDraw a, b;
    const SimSettings s = run_settings(sc, 1, k, 0.0, &a);
    (void)run_settings(sc, 1, k, 0.0, &b);
    EXPECT_EQ(a.position_m, b.position_m);
    EXPECT_EQ(a.wind_speed_m_s, b.wind_speed_m_s);
    EXPECT_EQ(s.seed, run_seed(1, k));
    const Vec3 off = a.position_m - sc.settings.initial.p_TB;
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(off(i)), d.position_pm_m(i) + 1e-12);
    }
    EXPECT_GE(a.wind_speed_m_s, d.wind_speed_m_s[0] - 1e-9);
    EXPECT_LE(a.wind_speed_m_s, d.wind_speed_m_s[1] + 1e-9);
    EXPECT_NEAR(a.mass_kg / sc.settings.vehicle.mass_kg, 1.0, d.mass_pm + 1e-12);
    EXPECT_NEAR(a.max_thrust_n / sc.settings.vehicle.max_thrust_n, 1.0, d.thrust_pm + 1e-12);
    // Released hovering, leaning into the mean wind: the thrust's vertical part holds the weight.
    const double up = s.initial.q_TB.toRotationMatrix()(2, 2);
    EXPECT_NEAR(s.initial.rotor_n[0] * 4.0 * up, a.mass_kg * 9.80665, 1e-9) << "released hovering";
    EXPECT_DOUBLE_EQ(s.stop_after_landing_s, 0.5);
    spread_x = std::max(spread_x, std::abs(off.x()));
  }
  EXPECT_GT(spread_x, 0.5 * d.position_pm_m.x()) << "the draws spread";
  EXPECT_NE(run_seed(1, 0), run_seed(1, 1));
  EXPECT_NE(run_seed(1, 0), run_seed(2, 0));
}

TEST(Dispersion, DeckPhasesAndAmplitudes) {
  const Scenario sc = campaign_scenario("campaign-deck.toml");
  const SimSettings a = run_settings(sc, 1, 0, 0.0), b = run_settings(sc, 1, 1, 0.0);
  ASSERT_GT(sc.settings.deck.roll[0].amplitude, 0.0);
  EXPECT_NE(a.deck.roll[0].phase_rad, b.deck.roll[0].phase_rad) << "random phases";
  EXPECT_NEAR(a.deck.roll[0].amplitude / sc.settings.deck.roll[0].amplitude, 1.0,
              sc.dispersion.roll_amplitude_pm + 1e-12);
  // A component the file does not have stays absent.
  EXPECT_EQ(a.deck.roll[3].amplitude, 0.0);
}

TEST(Dispersion, UnknownKeyAndOutOfRangeAreErrorsNamingTheKey) {
  for (const char* body :
       {"mass_pm = 0.05\nmas_pm = 1\n", "mass_pm = 2.0\n", "wind_speed_m_s = [3.0, 1.0]\n"}) {
    TomlDocument doc = TomlDocument::parse(std::string("[dispersion]\n") + body, "d.toml");
    TableReader root = doc.root();
    auto t = root.optional_table("dispersion");
    ASSERT_TRUE(t);
    try {
      (void)read_dispersion(*t);
      ADD_FAILURE() << "accepted: " << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("d.toml:"), std::string::npos) << e.what();
    }
  }
}

TEST(Campaign, PercentilesInterpolateBetweenOrderStatistics) {
  const Percentiles p = Percentiles::of({5.0, 1.0, 4.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(p.p50, 3.0);
  EXPECT_DOUBLE_EQ(p.p95, 4.8);  // h = 0.95 · 4 = 3.8 → 4 + 0.8 · (5 − 4)
  EXPECT_DOUBLE_EQ(p.max, 5.0);
  const Percentiles e = Percentiles::of({});
  EXPECT_TRUE(std::isnan(e.p95));
  EXPECT_EQ(e.n, 0u);
}

TEST(Campaign, SummaryCountsAndJsonSaysNullForNever) {
  std::vector<RunOutcome> runs(3);
  for (int k = 0; k < 3; ++k) {
    runs[static_cast<std::size_t>(k)].index = k;
  }
  runs[0].touched_down = runs[0].landed = runs[0].locked = true;
  runs[0].touchdown_offset_m = 0.02;
  runs[0].touchdown_speed_m_s = 0.2;
  runs[0].time_to_land_s = 12.0;
  runs[1].touched_down = runs[1].crashed = runs[1].locked = true;
  runs[1].touchdown_offset_m = 0.04;
  runs[1].touchdown_speed_m_s = 1.4;
  runs[1].time_to_land_s = std::nan("");
  runs[2].failsafe = true;  // never touched down, and never locked the target
  const CampaignSummary s = summarise(runs);
  EXPECT_EQ(s.runs, 3);
  EXPECT_EQ(s.landed, 1);
  EXPECT_EQ(s.crashes, 1);
  EXPECT_EQ(s.failsafes, 1);
  EXPECT_EQ(s.touched_down, 2);
  EXPECT_EQ(s.not_landed, (std::vector<int>{1, 2}));
  EXPECT_EQ(s.never_locked, (std::vector<int>{2}));  // the crash had locked: it failed in flight
  EXPECT_DOUBLE_EQ(s.touchdown_offset_m.max, 0.04);
  EXPECT_EQ(s.time_to_land_s.n, 1u);

  TomlDocument doc = TomlDocument::parse(
      "[goals]\ntouchdown_offset_p95_m = 0.03\nlanded_fraction = 0.99\nsim_speed_x = 20\n",
      "g.toml");
  TableReader root = doc.root();
  auto gt = root.optional_table("goals");
  const Goals goals = Goals::read(*gt);
  CampaignInfo info;
  info.scenario = "x";
  info.target = "H-1";
  info.goals = &goals;
  const std::string json = campaign_json(info, s);
  EXPECT_NE(json.find("\"landed\": 1,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"not_landed\": [1, 2],"), std::string::npos) << json;
  EXPECT_NE(json.find("\"never_locked\": [2],"), std::string::npos) << json;
  EXPECT_NE(json.find("\"touchdown_offset_p95_m\": {\"goal\": 0.03, \"bound\": \"max\", "
                      "\"value\": " +
                      shortest(s.touchdown_offset_m.p95) + ", \"met\": false}"),
            std::string::npos)
      << json;
  EXPECT_NEAR(s.touchdown_offset_m.p95, 0.039, 1e-12);
  EXPECT_NE(json.find("\"landed_fraction\": {\"goal\": 0.99, \"bound\": \"min\""),
            std::string::npos);
  EXPECT_EQ(json.find(": -1"), std::string::npos) << "no -1 for never";
  // Machine-dependent figures only below "timing".
  const std::size_t timing = json.find("\"timing\"");
  ASSERT_NE(timing, std::string::npos);
  EXPECT_GT(json.find("sim_speed_x"), timing);
  EXPECT_GT(json.find("\"jobs\""), timing);
  // The speed goal beside the figure, each key once (a repeated key is not JSON a reader keeps).
  EXPECT_NE(json.find("\"sim_speed_x_goal\": {\"goal\": 20, \"bound\": \"min\""), std::string::npos)
      << json;
  const std::size_t figure = json.find("\"sim_speed_x\":");
  ASSERT_NE(figure, std::string::npos) << json;
  EXPECT_EQ(json.find("\"sim_speed_x\":", figure + 1), std::string::npos) << json;
  const std::string text = campaign_text(info, s);
  EXPECT_NE(text.find("(goal <= 3 cm: missed)"), std::string::npos) << text;
  EXPECT_NE(text.find("(goal >= 99 %: missed)"), std::string::npos) << text;
  EXPECT_NE(text.find("never_locked           1 of them (2): the target never locked"),
            std::string::npos)
      << text;

  // Nothing touched down: the percentiles are null, the text says never.
  const CampaignSummary none = summarise({runs[2]});
  EXPECT_NE(campaign_json(info, none)
                .find("\"touchdown_offset_m\": {\"p50\": null, \"p95\": "
                      "null, \"max\": null}"),
            std::string::npos);
  EXPECT_NE(campaign_text(info, none).find("never"), std::string::npos);
}

// The blind end of a landing (the deck campaign's offsets grow with it): timed from the last
// vision update the estimator accepted before the touchdown, not from one after it, with the
// truth's height then; a run without a touchdown has none; runs.csv carries it per run.
TEST(Campaign, TheBlindEndOfALandingIsTimedFromTheLastVisionUpdate) {
  SimResult r;
  for (int k = 0; k <= 12; ++k) {
    SimRecord q;
    q.t_s = 0.5 * k;
    q.p_level = Vec3(0.0, 0.0, -(1.0 - 0.15 * q.t_s));
    // Vision updates up to t = 2 s, none while blind, one after the touchdown at 5 s.
    q.nis.vision_position.count = static_cast<std::uint32_t>(std::min(k, 4) + (k == 12 ? 1 : 0));
    r.records.push_back(q);
  }
  r.touchdown_t_s = 5.0;
  const SimMetrics m = compute_metrics(r, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(m.last_vision_s, 2.0);
  EXPECT_NEAR(m.blind_s, 3.0, 1e-12);
  EXPECT_NEAR(m.blind_from_m, 0.7, 1e-12);
  EXPECT_NE(format_metrics(m, r).find("blind                  3.000 s from 0.700 m"),
            std::string::npos)
      << format_metrics(m, r);
  SimResult never = r;
  never.touchdown_t_s = -1.0;
  const SimMetrics n = compute_metrics(never, 0.0, 1.0);
  EXPECT_LT(n.blind_s, 0.0);
  EXPECT_LT(n.blind_from_m, 0.0);

  std::vector<RunOutcome> runs(2);
  runs[0].touched_down = runs[0].landed = runs[0].locked = true;
  runs[0].metrics = m;
  runs[1].metrics = n;  // no touchdown: not in the percentiles, empty cells
  const CampaignSummary s = summarise(runs);
  EXPECT_EQ(s.blind_s.n, 1u);
  EXPECT_NEAR(s.blind_s.max, 3.0, 1e-12);
  CampaignInfo info;
  EXPECT_NE(campaign_json(info, s).find("\"blind_s\": {\"p50\": 3,"), std::string::npos)
      << campaign_json(info, s);
  const auto cells = [](const std::string& line) {
    return std::count(line.begin(), line.end(), ',') + 1;
  };
  const std::string header = runs_csv_header();
  EXPECT_EQ(header.substr(header.size() - 28), "locked,blind_s,blind_from_m\n") << header;
  const std::string row0 = runs_csv_row(runs[0]), row1 = runs_csv_row(runs[1]);
  EXPECT_EQ(cells(row0), cells(header));
  EXPECT_EQ(cells(row1), cells(header));
  EXPECT_EQ(row0.substr(row0.size() - 9), ",1,3,0.7\n") << row0;
  EXPECT_EQ(row1.substr(row1.size() - 5), ",0,,\n") << row1;
}

TEST(Goals, UnknownGoalIsAnErrorNamingTheKey) {
  TomlDocument doc = TomlDocument::parse("[goals]\ntouchdown_ofset_m = 0.03\n", "g.toml");
  TableReader root = doc.root();
  auto t = root.optional_table("goals");
  EXPECT_THROW((void)Goals::read(*t), ConfigError);
}

TEST(Campaign, OutlineOfEachTarget) {
  const std::string h = target_outline_csv(load_target_file(kSrc + "/config/targets/h1.toml"));
  EXPECT_EQ(h.rfind("polyline,x_m,y_m\n", 0), 0u);
  EXPECT_NE(h.find("\n2,"), std::string::npos) << "H and two ring circles";
  const std::string m = target_outline_csv(load_target_file(kSrc + "/config/targets/mt1.toml"));
  EXPECT_NE(m.find("\n9,"), std::string::npos) << "board, 4 windows, 5 lights";
}

}  // namespace
}  // namespace deckhand::sim
