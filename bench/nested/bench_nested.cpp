// The nested estimator's CPU time per frame (issue 20): MT-1N on cam-moire and H-1N on
// cam-pelican at altitudes where the outer marker is read, where the inner one is, and at the
// handover (both estimators on one frame); the reference estimator on the reference target at
// the same pose beside it. Frames rendered once before timing; the estimator keeps running.
#include <benchmark/benchmark.h>

#include <random>

#include "tests/unit/nested/nested_scenes.h"

namespace {

using namespace deckhand;
using namespace deckhand::nested::test;

void run_at(benchmark::State& state, Family f, double h, bool reference) {
  Rig rig(f, Mode::kNested, reference ? reference_target(f) : nested_target(f));
  std::mt19937_64 rng(5);
  SceneOptions o;
  o.yaw_deg = 30;
  o.any_yaw = false;
  const Scene s = landing_scene(rng, h, o);
  rig.renderer.render_into(s.request, rig.frame);
  std::int64_t t = 0;
  std::uint64_t n = 0, ok = 0;
  for (auto _ : state) {
    const VisionMeasurement m = rig.est->process(rig.view(), n++, t);
    t += 33'333'333;
    ok += m.ok() ? 1 : 0;
    benchmark::DoNotOptimize(m);
  }
  state.counters["found"] = static_cast<double>(ok) / static_cast<double>(n);
}

void BM_Mt1n(benchmark::State& st) {
  run_at(st, Family::kMoire, static_cast<double>(st.range(0)) / 100.0, false);
}
void BM_Mt1(benchmark::State& st) {
  run_at(st, Family::kMoire, static_cast<double>(st.range(0)) / 100.0, true);
}
void BM_H1n(benchmark::State& st) {
  run_at(st, Family::kH, static_cast<double>(st.range(0)) / 100.0, false);
}
void BM_H1(benchmark::State& st) {
  run_at(st, Family::kH, static_cast<double>(st.range(0)) / 100.0, true);
}

// Altitude in cm: MT-1N 60 (MT-1), 40 (inner, after the handover), 15 (inner); H-1N 90 (H-1),
// 30 and 12 (inner H).
BENCHMARK(BM_Mt1)->Arg(60)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Mt1n)->Arg(60)->Arg(40)->Arg(15)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_H1)->Arg(90)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_H1n)->Arg(90)->Arg(30)->Arg(12)->Unit(benchmark::kMicrosecond);

}  // namespace
