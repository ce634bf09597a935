// The stages after vision, per frame, as dh-estimator and dh-ppm run them: the IMU samples of
// one frame interval propagated, one vision pose fused 60 ms late (delayed fusion re-runs the
// buffered IMU), the flight-mode step, the controller step and the PPM channel mapping.
// Counters: wall-clock p50/p99/max and thread-CPU p50/p99 per frame from LatencyHistograms (issue
// 8's goal: < 1 ms at p99).
#include <benchmark/benchmark.h>
#include <time.h>

#include <cstdint>

#include "bench/daemon/ppm_map.h"
#include "config/daemon_config.h"
#include "control/landing_controller.h"
#include "core/clock.h"
#include "core/latency_histogram.h"
#include "estimation/state_estimator.h"
#include "flight/flight_modes.h"

namespace deckhand {
namespace {

constexpr std::int64_t kImuPeriodNs = 5 * kNsPerMs;  // 200 Hz
constexpr std::int64_t kFramePeriodNs = 33'333'333;  // 30 fps
constexpr std::int64_t kVisionDelayNs = 60 * kNsPerMs;

// CPU time of this thread: what the stages cost, without the preemption a loaded shared machine
// adds to the wall clock.
std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

VisionMeasurement pose_at(std::int64_t t_ns, std::uint64_t frame) {
  VisionMeasurement m;
  m.t_capture_ns = t_ns;
  m.frame = frame;
  m.status = VisionStatus::kOk;
  m.flags = kFlagAttitudeFromVision;
  m.target_from_body.p = Vec3(0.01, -0.02, -0.6);
  m.covariance.setZero();
  m.covariance.diagonal() << 1e-6, 1e-6, 4e-6, 1e-4, 1e-4, 1e-4;
  return m;
}

struct Stages {
  DaemonConfig config = default_daemon_config();
  est::StateEstimator state{config.ekf};
  flight::FlightModeMachine modes{config.flight, true};
  control::LandingController controller{config.control};
  std::int64_t t_ns = 1'000 * kNsPerMs;
  std::uint64_t frame = 0;

  void imu_until(std::int64_t t_end) {
    for (; t_ns < t_end; t_ns += kImuPeriodNs) {
      est::ImuSample s;
      s.t_ns = t_ns;
      s.accel_m_s2 = Vec3(0.0, 0.0, -9.80665);
      state.add_imu(s);
    }
  }
  // One frame interval; returns the PPM channel so nothing is optimised away.
  std::int64_t frame_step() {
    imu_until(t_ns + kFramePeriodNs);
    state.add_vision(pose_at(t_ns - kVisionDelayNs, frame++));
    flight::FlightInputs in;
    in.t_ns = t_ns;
    in.arm_request = true;
    in.engage_request = modes.mode() != flight::FlightMode::kDisarmed;  // rising edge once armed
    modes.step(in, state.nav());
    const StickCommand s = controller.step(state.nav(), control::Setpoint{});
    return bench::map_to_ppm(s.collective, s.roll, s.pitch, s.yaw);
  }
};

void BM_StagesAfterVisionPerFrame(benchmark::State& st) {
  Stages s;
  for (int i = 0; i < 90; ++i) {  // 3 s: initialised, locked, hovering
    s.frame_step();
  }
  LatencyHistogram h, cpu;
  for (auto _ : st) {
    const std::int64_t t0 = monotonic_ns();
    const std::int64_t c0 = thread_cpu_ns();
    benchmark::DoNotOptimize(s.frame_step());
    cpu.add(thread_cpu_ns() - c0);
    h.add(monotonic_ns() - t0);
  }
  st.counters["cpu_p50_us"] = static_cast<double>(cpu.quantile_ns(0.5)) * 1e-3;
  st.counters["cpu_p99_us"] = static_cast<double>(cpu.quantile_ns(0.99)) * 1e-3;
  st.counters["p50_us"] = static_cast<double>(h.quantile_ns(0.5)) * 1e-3;
  st.counters["p99_us"] = static_cast<double>(h.quantile_ns(0.99)) * 1e-3;
  st.counters["max_us"] = static_cast<double>(h.max_ns()) * 1e-3;
  st.counters["mode"] = static_cast<double>(s.modes.mode());
}
BENCHMARK(BM_StagesAfterVisionPerFrame)->MinTime(2.0);

// The same without the vision update: the IMU-rate part only (propagation + control per frame).
void BM_ImuAndControlPerFrame(benchmark::State& st) {
  Stages s;
  for (int i = 0; i < 90; ++i) {
    s.frame_step();
  }
  for (auto _ : st) {
    s.imu_until(s.t_ns + kFramePeriodNs);
    const StickCommand c = s.controller.step(s.state.nav(), control::Setpoint{});
    benchmark::DoNotOptimize(bench::map_to_ppm(c.collective, c.roll, c.pitch, c.yaw));
  }
}
BENCHMARK(BM_ImuAndControlPerFrame)->MinTime(1.0);

}  // namespace
}  // namespace deckhand
