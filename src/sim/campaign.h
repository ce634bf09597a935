#pragma once
// Campaigns (issue 20): N landings of one scenario, each with its own draw from the scenario's
// [dispersion] table, flown on J threads, summarised as the distribution of where and how the
// vehicle touched down. A layer over the simulator: each run is one run_sim() of the scenario's
// settings with that run's dispersion applied (dispersion.h), nothing inside the loop changes.
//
// Determinism: run k's seed is a hash of (campaign seed, k) alone, and everything random in the
// run derives from it, so run k is the same flight whatever J is and whichever thread flies it;
// the summary is computed from the runs in index order. Only the timing (wall and CPU seconds,
// sim_speed_x) depends on the machine.
//
// Thread-safe: run_campaign() starts and joins its own threads; the callback is called from
// them one at a time (under a lock), in completion order.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/dispersion.h"
#include "sim/scenario_file.h"
#include "sim/sim_loop.h"
#include "sim/sim_metrics.h"

namespace deckhand::sim {

// What decides whether a touchdown was a crash (the definition).
inline constexpr double kCrashSpeedM_S = 1.0;  // faster than this relative to the deck
inline constexpr double kCrashTiltDeg = 20.0;  // or tilted further from the deck's normal

// One landing of a campaign.
struct RunOutcome {
  int index = 0;
  std::uint64_t seed = 0;
  DispersionDraw draw;
  bool touched_down = false;
  bool landed = false;    // touched down, disarmed by the land detector, not a crash
  bool crashed = false;   // touched down faster than kCrashSpeedM_S or tilted beyond kCrashTiltDeg
  bool failsafe = false;  // went to FAILSAFE or handed back to the pilot on the way
  bool locked = false;    // the target was locked (HOVER reached) at some point of the run
  Vec2 touchdown_xy_m = Vec2::Zero();  // in the deck frame, from the target's centre
  double touchdown_offset_m = 0.0;
  double touchdown_speed_m_s = 0.0;  // down, relative to the deck surface
  double touchdown_tilt_deg = 0.0;   // the vehicle's z axis from the deck's normal
  double deck_tilt_deg = 0.0;        // the deck's own tilt at touchdown
  double time_to_land_s = 0.0;       // from the land request to touchdown (NaN: no request)
  flight::FlightMode final_mode = flight::FlightMode::kDisarmed;
  double simulated_s = 0.0;
  double cpu_s = 0.0;  // this run's thread CPU time
  std::uint64_t frames = 0, poses = 0;
  SimMetrics metrics;  // the flight's own figures (airborne window)
};

// p50, p95 (linear interpolation between order statistics) and the maximum; NaN when empty.
struct Percentiles {
  double p50 = 0.0, p95 = 0.0, max = 0.0;
  std::size_t n = 0;
  static Percentiles of(std::vector<double> values);
};

struct CampaignSummary {
  int runs = 0, touched_down = 0, landed = 0, failsafes = 0, crashes = 0;
  Percentiles touchdown_offset_m, touchdown_speed_m_s, touchdown_tilt_deg, time_to_land_s;
  Percentiles blind_s;          // the touchdowns' seconds from the last vision update (SimMetrics)
  std::vector<int> not_landed;  // run indices
  // The part of not_landed whose target never locked: the daemon never had the vehicle (a
  // release with the target outside the camera's view ends so); the rest failed in flight.
  std::vector<int> never_locked;
  double simulated_s = 0.0;
  // Timing (machine-dependent): wall-clock and summed thread CPU seconds, and simulated
  // seconds per wall-clock second per job, and per CPU second (what one idle core does).
  int jobs = 1;
  double wall_s = 0.0, cpu_s = 0.0;
  double sim_speed_x = 0.0, sim_speed_cpu_x = 0.0;
};

struct CampaignOptions {
  int runs = 1;
  int jobs = 1;
  std::uint64_t seed = 1;
  double duration_s = 0.0;  // each run's cap (0: the scenario's duration_s)
  // Called after each run (one call at a time), with the run's full result (records) and the
  // number of runs done so far.
  std::function<void(const RunOutcome&, const SimResult&, int done)> on_run;
};

struct CampaignResult {
  std::vector<RunOutcome> runs;  // by index
  CampaignSummary summary;
};

// The seed of run `index` of a campaign seeded `seed`.
std::uint64_t run_seed(std::uint64_t seed, int index) noexcept;

// The settings run `index` flies: the scenario's, dispersed, ended shortly after the landing.
SimSettings run_settings(const Scenario& sc, std::uint64_t campaign_seed, int index,
                         double duration_s, DispersionDraw* draw = nullptr);

// Flies one run and judges it.
RunOutcome fly_run(const Scenario& sc, std::uint64_t campaign_seed, int index, double duration_s,
                   SimResult* result = nullptr);

// Throws std::invalid_argument for runs < 1 or jobs < 1; rethrows the first exception a run
// threw (after the other threads have stopped).
CampaignResult run_campaign(const Scenario& sc, const CampaignOptions& o);

CampaignSummary summarise(const std::vector<RunOutcome>& runs);

}  // namespace deckhand::sim
