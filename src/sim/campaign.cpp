#include "sim/campaign.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "render/random.h"
#include "render/ray_table.h"

namespace deckhand::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The land detector has disarmed: half a second more shows the vehicle resting, then stop.
constexpr double kAfterLandingS = 0.5;

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

Percentiles Percentiles::of(std::vector<double> v) {
  Percentiles p;
  p.n = v.size();
  if (v.empty()) {
    p.p50 = p.p95 = p.max = kNaN;
    return p;
  }
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const double h = q * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(h);
    if (lo + 1 >= v.size()) {
      return v.back();
    }
    return v[lo] + (h - static_cast<double>(lo)) * (v[lo + 1] - v[lo]);
  };
  p.p50 = at(0.50);
  p.p95 = at(0.95);
  p.max = v.back();
  return p;
}

std::uint64_t run_seed(std::uint64_t seed, int index) noexcept {
  return render::mix64(render::mix64(seed) ^ (0x72756eULL + static_cast<std::uint64_t>(index)));
}

SimSettings run_settings(const Scenario& sc, std::uint64_t campaign_seed, int index,
                         double duration_s, DispersionDraw* draw) {
  SimSettings s = disperse(sc.settings, sc.dispersion, run_seed(campaign_seed, index), draw);
  if (duration_s > 0.0) {
    s.duration_s = duration_s;
  }
  s.stop_after_landing_s = kAfterLandingS;
  return s;
}

RunOutcome fly_run(const Scenario& sc, std::uint64_t campaign_seed, int index, double duration_s,
                   SimResult* result) {
  RunOutcome o;
  o.index = index;
  o.seed = run_seed(campaign_seed, index);
  const SimSettings s = run_settings(sc, campaign_seed, index, duration_s, &o.draw);
  const double cpu0 = thread_cpu_s();
  SimResult r = run_sim(s);
  o.cpu_s = thread_cpu_s() - cpu0;
  o.metrics = compute_metrics(r, sc.metrics_from_s, s.daemon.flight.hover_height_m);
  o.simulated_s = r.records.empty() ? 0.0 : r.records.back().t_s;
  o.frames = r.counters.frames;
  o.poses = r.counters.poses;
  o.final_mode = o.metrics.final_mode;
  o.failsafe = o.metrics.first_failsafe_s >= 0.0 || o.metrics.first_handback_s >= 0.0;
  o.locked = o.metrics.first_hover_s >= 0.0;
  o.touched_down = r.touchdown_t_s >= 0.0;
  o.time_to_land_s = kNaN;
  if (o.touched_down) {
    o.touchdown_xy_m = r.touchdown_p.head<2>();
    o.touchdown_offset_m = o.touchdown_xy_m.norm();
    o.touchdown_speed_m_s = r.touchdown_speed_m_s;
    o.touchdown_tilt_deg = rad_to_deg(r.touchdown_tilt_rad);
    o.deck_tilt_deg = rad_to_deg(std::acos(std::cos(r.touchdown_deck_att.roll_rad) *
                                           std::cos(r.touchdown_deck_att.pitch_rad)));
    o.crashed =
        std::abs(o.touchdown_speed_m_s) > kCrashSpeedM_S || o.touchdown_tilt_deg > kCrashTiltDeg;
    o.landed = !o.crashed && r.disarmed_s >= 0.0;
    if (s.land_at_s >= 0.0) {
      o.time_to_land_s = r.touchdown_t_s - s.land_at_s;
    }
  }
  if (result != nullptr) {
    *result = std::move(r);
  }
  return o;
}

CampaignSummary summarise(const std::vector<RunOutcome>& runs) {
  CampaignSummary m;
  m.runs = static_cast<int>(runs.size());
  std::vector<double> offset, speed, tilt, time, blind;
  for (const RunOutcome& o : runs) {
    m.touched_down += o.touched_down ? 1 : 0;
    m.landed += o.landed ? 1 : 0;
    m.crashes += o.crashed ? 1 : 0;
    m.failsafes += o.failsafe ? 1 : 0;
    m.simulated_s += o.simulated_s;
    m.cpu_s += o.cpu_s;
    if (!o.landed) {
      m.not_landed.push_back(o.index);
      if (!o.locked) {
        m.never_locked.push_back(o.index);
      }
    }
    if (o.touched_down) {
      offset.push_back(o.touchdown_offset_m);
      speed.push_back(o.touchdown_speed_m_s);
      tilt.push_back(o.touchdown_tilt_deg);
      if (std::isfinite(o.time_to_land_s)) {
        time.push_back(o.time_to_land_s);
      }
      if (o.metrics.blind_s >= 0.0) {
        blind.push_back(o.metrics.blind_s);
      }
    }
  }
  m.touchdown_offset_m = Percentiles::of(std::move(offset));
  m.touchdown_speed_m_s = Percentiles::of(std::move(speed));
  m.touchdown_tilt_deg = Percentiles::of(std::move(tilt));
  m.time_to_land_s = Percentiles::of(std::move(time));
  m.blind_s = Percentiles::of(std::move(blind));
  m.sim_speed_cpu_x = m.cpu_s > 0.0 ? m.simulated_s / m.cpu_s : 0.0;
  return m;
}

CampaignResult run_campaign(const Scenario& sc, const CampaignOptions& o) {
  if (o.runs < 1 || o.jobs < 1) {
    throw std::invalid_argument("campaign: runs and jobs must be at least 1");
  }
  CampaignResult out;
  out.runs.resize(static_cast<std::size_t>(o.runs));
  // The pixel-centre and sub-pixel ray tables live while some renderer of the camera does:
  // hold them for the campaign, so each run does not build them again (~0.1 s each).
  const auto keep_centres = render::shared_ray_table(sc.settings.camera.model, 1);
  const auto keep_subpixels = render::shared_ray_table(sc.settings.camera.model, 2);
  std::atomic<int> next{0};
  std::mutex lock;
  std::exception_ptr failure;
  int done = 0;
  const int jobs = std::min(o.jobs, o.runs);
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= o.runs) {
        return;
      }
      try {
        SimResult r;
        RunOutcome outcome = fly_run(sc, o.seed, k, o.duration_s, o.on_run ? &r : nullptr);
        const std::lock_guard<std::mutex> guard(lock);
        out.runs[static_cast<std::size_t>(k)] = outcome;
        ++done;
        if (o.on_run) {
          o.on_run(outcome, r, done);
        }
      } catch (...) {
        const std::lock_guard<std::mutex> guard(lock);
        if (!failure) {
          failure = std::current_exception();
        }
        next.store(o.runs);  // the others stop after their current run
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(jobs - 1));
  for (int j = 1; j < jobs; ++j) {
    threads.emplace_back(work);
  }
  work();
  for (std::thread& t : threads) {
    t.join();
  }
  if (failure) {
    std::rethrow_exception(failure);
  }
  out.summary = summarise(out.runs);
  out.summary.jobs = jobs;
  out.summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.summary.sim_speed_x =
      out.summary.wall_s > 0.0 ? out.summary.simulated_s / (out.summary.wall_s * jobs) : 0.0;
  return out;
}

}  // namespace deckhand::sim
