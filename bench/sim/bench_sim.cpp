// Closed-loop simulator speed (issue 9: `deckhand sim` at >= 10x real time on one core) and
// where its time goes: the whole loop on the hover scenarios, then its parts — one rendered
// frame, one vision estimate, and the loop with (almost) no camera frames, i.e. physics at
// 1 kHz, IMU and its wire, EKF, flight modes, controller and the PPM/trainer path.
// Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/loop_renderer.h"
#include "render/renderer.h"
#include "replay/estimator_factory.h"
#include "sim/scenario_file.h"
#include "sim/sim_loop.h"

namespace {

using namespace deckhand;

// Long enough that the run is dominated by its steady hover, short enough for repetitions.
constexpr double kSimSeconds = 3.0;

// Benchmark argument → scenario: 0 hover-moire (MT-1, cam-moire 640×480 YUYV), 1 hover-h (H-1,
// cam-pelican 752×480 GREY), 2 campaign-mt1, 3 campaign-h1, 4 campaign-deck (issue 20).
sim::Scenario scenario(std::int64_t which) {
  static const char* const kNames[] = {"hover-moire", "hover-h", "campaign-mt1", "campaign-h1",
                                       "campaign-deck"};
  const char* name = kNames[which];
  return sim::load_scenario_file(std::string(DECKHAND_SOURCE_DIR "/config/scenarios/") + name +
                                 ".toml");
}

// The request the simulator makes for the first exposure (vehicle at its release pose, at rest,
// deck at its t = 0 attitude), so the frame costs match the loop's.
render::RenderRequest first_request(const sim::SimSettings& s) {
  render::RenderRequest req;
  req.target_from_body = Pose{s.initial.q_TB.toRotationMatrix(), s.initial.p_TB};
  if (s.exposure_s > 0.0) {
    req.target_from_body_end = req.target_from_body;
  }
  req.seed = s.seed * 1'000'003ULL;
  req.scene_seed = s.seed;
  req.noise = s.camera_noise;
  return req;
}

// run_sim builds its renderer each run, and the renderer's ray table (~0.1 s) lives only while
// some renderer of that camera does; a 30–60 s scenario pays it once, so holding one here keeps
// the short benchmark runs at the steady per-simulated-second cost. BM_SimSetup measures the
// table and the rest of the construction separately.
void run_and_report(benchmark::State& state, const sim::SimSettings& s) {
  const render::Renderer keep_ray_table(s.camera, s.target);
  double wall_s = 0.0;
  std::uint64_t frames = 0, poses = 0;
  sim::SimRecord last;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const sim::SimResult r = sim::run_sim(s);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    frames += r.counters.frames;
    poses += r.counters.poses;
    last = r.records.back();
  }
  const double iterations = static_cast<double>(state.iterations());
  const double sim_s = iterations * s.duration_s;
  // kIsRate divides by the CPU time (what one idle core would do); the wall-clock factor is
  // what a user sees on this machine as loaded as it is.
  state.counters["rt_factor"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  state.counters["rt_factor_wall"] = sim_s / wall_s;
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["frames_per_run"] = static_cast<double>(frames) / iterations;
  state.counters["pose_fraction"] =
      frames > 0 ? static_cast<double>(poses) / static_cast<double>(frames) : 0.0;
  // What the flight core was doing at the end (est::NavStatus, flight::FlightMode): a run
  // whose estimator never initialised or that fell back to the pilot costs less per step.
  state.counters["final_nav_status"] = last.nav_status;
  state.counters["final_mode"] = static_cast<double>(last.mode);
}

// The whole closed loop as the scenario file sets it (30 fps camera).
void BM_SimRun(benchmark::State& state) {
  sim::SimSettings s = scenario(state.range(0)).settings;
  s.duration_s = kSimSeconds;
  run_and_report(state, s);
}
BENCHMARK(BM_SimRun)
    ->ArgName("scenario")  // 0 hover-moire, 1 hover-h
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

// Everything but the camera: the first exposure (t = 0) is still rendered and processed, the
// next would be after the run's end. The flight core then dead-reckons on the IMU, so the EKF
// does no delayed-fusion replays here. Two durations, because each run also pays the
// construction (estimator, flight core; not the ray table): the difference between them is the
// loop's own cost per simulated second.
void BM_SimNoCamera(benchmark::State& state) {
  sim::SimSettings s = scenario(state.range(0)).settings;
  s.duration_s = static_cast<double>(state.range(1));
  s.camera_fps = 1.0 / (s.duration_s + 1.0);
  run_and_report(state, s);
}
BENCHMARK(BM_SimNoCamera)
    ->ArgNames({"scenario", "sim_s"})
    ->Args({0, 3})
    ->Args({0, 9})
    ->Args({1, 3})
    ->Args({1, 9})
    ->Unit(benchmark::kMillisecond);

// What every run pays once: renderer (ray table), estimator, flight core, models — plus the
// loop's first step with its frame (duration must be > 0).
void BM_SimSetup(benchmark::State& state) {
  sim::SimSettings s = scenario(state.range(0)).settings;
  s.duration_s = 1e-3;
  for (auto _ : state) {
    const sim::SimResult r = sim::run_sim(s);
    benchmark::DoNotOptimize(r.records.data());
  }
}
BENCHMARK(BM_SimSetup)
    ->ArgName("scenario")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

// One exposure as the loop renders it (2×2 supersampling, noise per the scenario, motion-blur
// end pose set, so the blur path decides the time samples as in the loop).
void BM_SimRenderFrame(benchmark::State& state) {
  const sim::SimSettings s = scenario(state.range(0)).settings;
  render::Renderer r(s.camera, s.target);
  std::vector<std::uint8_t> out(r.frame_bytes());
  render::RenderRequest req = first_request(s);
  const render::RenderStats st = r.render_into(req, out);
  std::uint64_t seed = req.seed;
  for (auto _ : state) {
    req.seed = ++seed;
    benchmark::DoNotOptimize(r.render_into(req, out));
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["time_samples"] = st.time_samples;
}
BENCHMARK(BM_SimRenderFrame)->ArgName("scenario")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The loop renderer (issue 20: the loop's camera path) on the same request, the vehicle moved to
// height_mm over the target (the release pose's attitude), 0.1 m/s lateral motion over the
// exposure.
void BM_SimLoopRenderFrame(benchmark::State& state) {
  const sim::SimSettings s = scenario(state.range(0)).settings;
  render::LoopRenderer r(s.camera, s.target);
  std::vector<std::uint8_t> out(r.frame_bytes());
  render::RenderRequest req = first_request(s);
  req.target_from_body.p = Vec3(0.01, 0.02, -1e-3 * static_cast<double>(state.range(1)));
  req.target_from_body_end = req.target_from_body;
  req.target_from_body_end->p.x() += 0.1 * 0.5 * s.exposure_s;
  std::uint64_t seed = req.seed;
  for (auto _ : state) {
    req.seed = ++seed;
    benchmark::DoNotOptimize(r.render_into(req, out));
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["interior_tiles"] =
      static_cast<double>(r.interior_tiles()) / static_cast<double>(r.tiles());
}
BENCHMARK(BM_SimLoopRenderFrame)
    ->ArgNames({"scenario", "height_mm"})
    ->Args({2, 1000})
    ->Args({2, 500})
    ->Args({2, 350})
    ->Args({3, 2500})
    ->Args({3, 1000})
    ->Args({3, 500})
    ->Unit(benchmark::kMillisecond);

// The scenario's vision estimator on that frame, tracking from the previous call as in the loop.
void BM_SimVisionFrame(benchmark::State& state) {
  const sim::SimSettings s = scenario(state.range(0)).settings;
  render::Renderer r(s.camera, s.target);
  const std::vector<std::uint8_t> frame = r.render(first_request(s));
  const std::unique_ptr<PoseEstimator> vision =
      replay::make_estimator(s.camera, s.target, s.estimator);
  const ImageView view = make_view(frame, s.camera.model.pixel_format(), s.camera.model.width(),
                                   s.camera.model.height());
  std::uint64_t n = 0, ok = 0;
  for (auto _ : state) {
    const VisionMeasurement m = vision->process(view, n, static_cast<std::int64_t>(n) * 33'333'333);
    ok += m.ok() ? 1 : 0;
    ++n;
  }
  state.counters["pose_fraction"] = n > 0 ? static_cast<double>(ok) / static_cast<double>(n) : 0.0;
}
BENCHMARK(BM_SimVisionFrame)->ArgName("scenario")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
