// Cost of one estimator+control step's parts, on the synthetic flight of the tests.
#include <benchmark/benchmark.h>

#include <array>

#include "control/landing_controller.h"
#include "estimation/delayed_fusion.h"
#include "estimation/error_state_ekf.h"
#include "estimation/per_axis_filter.h"
#include "estimation/state_estimator.h"
#include "flight/flight_modes.h"
#include "sim.h"
#include "telemetry/mavlink.h"
#include "telemetry/nav_messages.h"

namespace {

using namespace deckhand;
using namespace deckhand::est;

struct Data {
  std::vector<ImuSample> imu;
  std::vector<VisionSample> vision;
  Data() {
    const EkfConfig c;
    sim::SimConfig s;
    s.duration_s = 10.0;
    StateEstimator helper(c);
    for (const sim::Event& e : sim::simulate(s, c)) {
      if (e.kind == sim::Event::Kind::kImu) {
        imu.push_back(e.imu);
      } else if (e.kind == sim::Event::Kind::kVision) {
        VisionSample v;
        helper.to_sample(e.vision, v);
        vision.push_back(v);
      }
    }
  }
};
const Data& data() {
  static const Data d;
  return d;
}

template <class Filter>
typename Filter::State initialised_state(const Filter& f) {
  const Data& d = data();
  typename Filter::State s = f.initial(d.imu[0]);
  for (std::size_t k = 1; k < 200; ++k) {
    f.propagate(s, d.imu[k - 1], d.imu[k]);
  }
  VisionSample v = d.vision[30];
  v.t_ns = s.t_ns;
  f.fuse_vision(s, v);
  return s;
}

template <class Filter>
void BM_Predict(benchmark::State& state) {
  const Filter f{EkfConfig{}};
  const Data& d = data();
  auto s = initialised_state(f);
  std::size_t k = 200;
  for (auto _ : state) {
    auto copy = s;
    f.propagate(copy, d.imu[k], d.imu[k + 1]);
    benchmark::DoNotOptimize(copy);
    k = k + 1 < d.imu.size() - 1 ? k + 1 : 200;
  }
}
BENCHMARK_TEMPLATE(BM_Predict, ErrorStateEkf);
BENCHMARK_TEMPLATE(BM_Predict, PerAxisFilter);

template <class Filter>
void BM_VisionUpdate(benchmark::State& state) {
  const Filter f{EkfConfig{}};
  const Data& d = data();
  auto s = initialised_state(f);
  VisionSample v = d.vision[31];
  v.t_ns = s.t_ns;
  for (auto _ : state) {
    auto copy = s;
    f.fuse_vision(copy, v);  // position, yaw and roll/pitch (moiré flags)
    benchmark::DoNotOptimize(copy);
  }
}
BENCHMARK_TEMPLATE(BM_VisionUpdate, ErrorStateEkf);
BENCHMARK_TEMPLATE(BM_VisionUpdate, PerAxisFilter);

void BM_RangeUpdate(benchmark::State& state) {
  const ErrorStateEkf f{EkfConfig{}};
  auto s = initialised_state(f);
  RangeSample r;
  r.t_ns = s.t_ns;
  r.distance_m = -s.p(2);
  for (auto _ : state) {
    auto copy = s;
    f.fuse_range(copy, r);
    benchmark::DoNotOptimize(copy);
  }
}
BENCHMARK(BM_RangeUpdate);

// One vision pose arriving `delay` IMU steps late: rewind and re-propagate through the buffer.
void BM_DelayedVisionReplay(benchmark::State& state) {
  const EkfConfig c;
  const Data& d = data();
  const auto delay = static_cast<std::size_t>(state.range(0));
  DelayedFusion<ErrorStateEkf> fusion(ErrorStateEkf(c), c.history_slots());
  std::size_t k = 0, v = 0;
  for (; k < 400; ++k) {
    fusion.add_imu(d.imu[k]);
    while (v < d.vision.size() && d.vision[v].t_ns + 80'000'000 <= d.imu[k].t_ns) {
      fusion.add_vision(d.vision[v++]);
    }
  }
  for (auto _ : state) {
    state.PauseTiming();
    if (k + 8 >= d.imu.size() || v >= d.vision.size()) {
      state.SkipWithError("ran out of synthetic data");
      break;
    }
    // Advance until the next pose is `delay` steps old.
    while (k < d.imu.size() &&
           d.imu[k].t_ns < d.vision[v].t_ns + static_cast<std::int64_t>(delay) * 5'000'000) {
      fusion.add_imu(d.imu[k++]);
    }
    state.ResumeTiming();
    fusion.add_vision(d.vision[v++]);
  }
  state.counters["replayed_steps"] = static_cast<double>(fusion.stats().max_replay_steps);
}
BENCHMARK(BM_DelayedVisionReplay)->Arg(10)->Arg(16)->Arg(20)->Iterations(200);

// The whole 10 s synthetic flight (200 Hz IMU, 30 Hz vision 80 ms late) through the
// estimator front: items = IMU steps, so the time per item is the mean cost of one step.
void BM_EstimatorFlight(benchmark::State& state) {
  const EkfConfig c;
  sim::SimConfig s;
  s.duration_s = 10.0;
  const std::vector<sim::Event> events = sim::simulate(s, c);
  std::int64_t imu_steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto est = std::make_unique<StateEstimator>(c);
    state.ResumeTiming();
    for (const sim::Event& e : events) {
      if (e.kind == sim::Event::Kind::kImu) {
        est->add_imu(e.imu);
        ++imu_steps;
      } else if (e.kind == sim::Event::Kind::kVision) {
        est->add_vision(e.vision);
      }
    }
    benchmark::DoNotOptimize(est->nav());
  }
  state.SetItemsProcessed(imu_steps);
}
BENCHMARK(BM_EstimatorFlight)->Unit(benchmark::kMillisecond);

void BM_ControllerStep(benchmark::State& state) {
  const ControlConfig c;
  control::LandingController ctl(c);
  NavState nav;
  nav.status = NavStatus::kTracking;
  nav.p_TB = Vec3(0.05, -0.02, -0.55);
  nav.attitude = {0.01, -0.02, 0.3};
  control::Setpoint sp;
  ctl.reset(nav, StickCommand::neutral(0.5));
  for (auto _ : state) {
    benchmark::DoNotOptimize(ctl.step(nav, sp));
    nav.p_TB(0) += 1e-6;
  }
}
BENCHMARK(BM_ControllerStep);

void BM_FlightModeStep(benchmark::State& state) {
  flight::FlightModeMachine fm(FlightConfig{}, true, nullptr, flight::FlightMode::kHover);
  flight::FlightInputs in;
  in.engage_request = true;
  NavState nav;
  nav.status = NavStatus::kTracking;
  nav.p_TB = Vec3(0.0, 0.0, -0.6);
  std::int64_t t = 0;
  for (auto _ : state) {
    t += 5'000'000;
    in.t_ns = nav.t_ns = nav.t_last_vision_ns = t;
    benchmark::DoNotOptimize(fm.step(in, nav));
  }
}
BENCHMARK(BM_FlightModeStep);

void BM_MavlinkLandingTarget(benchmark::State& state) {
  telemetry::MavlinkEncoder enc(1, 191);
  std::array<std::uint8_t, telemetry::kMaxFrameBytes> buf{};
  NavState nav;
  nav.status = NavStatus::kTracking;
  nav.p_TB = Vec3(0.1, 0.2, -0.7);
  const TelemetryConfig c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(enc.encode(telemetry::landing_target_ardupilot(nav, c, 1), buf));
  }
}
BENCHMARK(BM_MavlinkLandingTarget);

}  // namespace
