// Speed of the H-marker detector on cam-pelican frames (752×480 GREY, one core): the EDLines
// stage alone (issue goal ≤ 3 ms), the two-peak threshold, and the whole detector + pose per
// frame (goal < 5 ms) when tracking, when acquiring from scratch, and the corners baseline.
#include <benchmark/benchmark.h>

#include "scenarios.h"
#include "vision/hmarker/edlines.h"
#include "vision/hmarker/histogram_threshold.h"
#include "vision/hmarker/hmarker_estimator.h"

namespace deckhand::hmarker {
namespace {

struct Frames {
  test::Scenes scenes{DECKHAND_SOURCE_DIR};
  std::vector<std::vector<std::uint8_t>> images;  // a short sequence per condition
  std::vector<test::Condition> cond;
  Frames() {
    for (test::Condition c :
         {test::Condition::kClean, test::Condition::kOccluded, test::Condition::kHard}) {
      const auto seq = test::make_sequence(c, 24, 77, scenes.target, scenes.camera.model);
      for (const auto& f : seq) {
        images.push_back(scenes.render(f));
        cond.push_back(c);
      }
    }
  }
  ImageView view(std::size_t i) const { return make_view(images[i], PixelFormat::kGrey, 752, 480); }
  // Indices of one condition's frames.
  std::vector<std::size_t> of(test::Condition c) const {
    std::vector<std::size_t> r;
    for (std::size_t i = 0; i < cond.size(); ++i) {
      if (cond[i] == c) {
        r.push_back(i);
      }
    }
    return r;
  }
};

const Frames& frames() {
  static Frames f;
  return f;
}

void BM_EdLines(benchmark::State& state) {
  const Frames& f = frames();
  EdLinesDetector det(752, 480);
  BoundedVector<LineSegment> segs(4096);
  std::size_t i = 0, total = 0;
  for (auto _ : state) {
    det.detect(f.view(i % f.images.size()), PixelRect::full(752, 480), segs);
    total += segs.size();
    ++i;
  }
  state.counters["segments"] = double(total) / double(i);
}
BENCHMARK(BM_EdLines)->Unit(benchmark::kMillisecond);

void BM_TwoPeakThreshold(benchmark::State& state) {
  const Frames& f = frames();
  std::size_t i = 0;
  for (auto _ : state) {
    auto r = two_peak_threshold(f.view(i++ % f.images.size()), PixelRect::full(752, 480),
                                MarkerPolarity::kLightOnDark, {});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_TwoPeakThreshold)->Unit(benchmark::kMicrosecond);

// Whole estimator per frame over a condition's sequence; arg 0: clean, 1: occluded, 2: hard.
void run_estimator(benchmark::State& state, const HMarkerSettings& s) {
  const Frames& f = frames();
  const auto idx = f.of(static_cast<test::Condition>(state.range(0)));
  HMarkerEstimator est(f.scenes.camera, f.scenes.target, s);
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const auto m =
        est.process(f.view(idx[i % idx.size()]), i, static_cast<std::int64_t>(i) * 50'000'000);
    found += m.ok();
    ++i;
  }
  state.counters["found"] = double(found) / double(i);
}

void BM_EstimatorTracking(benchmark::State& state) {
  run_estimator(state, {});
}
BENCHMARK(BM_EstimatorTracking)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_EstimatorAcquire(benchmark::State& state) {
  HMarkerSettings s;
  s.detector.tracking = false;
  run_estimator(state, s);
}
BENCHMARK(BM_EstimatorAcquire)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_CornersBaseline(benchmark::State& state) {
  HMarkerSettings s;
  s.mode = HMarkerMode::kCorners;
  run_estimator(state, s);
}
BENCHMARK(BM_CornersBaseline)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace deckhand::hmarker
