// Speed of the H-marker detector on cam-pelican frames (752×480 GREY, one core): the EDLines
// stage alone (issue goal ≤ 3 ms), the two-peak threshold, and the whole detector + pose per
// frame (goal < 5 ms) when tracking, when acquiring from scratch, and the corners baseline.
#include <benchmark/benchmark.h>

#include <cmath>

#include "geometry/camera_file.h"
#include "render/renderer.h"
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

// Marker-free H-1 decks with clutter: nothing verifies, so every stage runs, the small-marker
// search (upsampled patches of H-shaped blobs) included — the cost of a frame while lost.
void BM_EstimatorMarkerFree(benchmark::State& state) {
  static const std::vector<std::vector<std::uint8_t>> imgs = [] {
    test::Scenes scenes{DECKHAND_SOURCE_DIR};
    std::vector<std::vector<std::uint8_t>> v;
    for (const auto& fr : test::make_sequence(test::Condition::kMarkerFree, 12, 78, scenes.target,
                                              scenes.camera.model)) {
      v.push_back(scenes.render(fr));
    }
    return v;
  }();
  HMarkerSettings s;
  s.detector.small.enabled = state.range(0) != 0;
  HMarkerEstimator est(frames().scenes.camera, frames().scenes.target, s);
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const auto m = est.process(make_view(imgs[i % imgs.size()], PixelFormat::kGrey, 752, 480), i,
                               static_cast<std::int64_t>(i) * 50'000'000);
    found += m.ok();
    ++i;
  }
  state.counters["found"] = double(found) / double(i);
}
BENCHMARK(BM_EstimatorMarkerFree)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The 5 cm printed helipad of the real photographs under its Pi camera (640×480) at 1.1–1.9 m:
// an H of 15–30 px, found only by the small-marker search. Arg 1: tracking, 0: acquiring.
void BM_SmallMarker(benchmark::State& state) {
  static const CameraFile cam = load_camera_file(std::string(DECKHAND_SOURCE_DIR) +
                                                 "/config/cameras/helipad-yolo-picam.toml");
  static const TargetFile tf = load_target_file(std::string(DECKHAND_SOURCE_DIR) +
                                                "/config/targets/helipad-yolo-octagon.toml");
  static const std::vector<std::vector<std::uint8_t>> imgs = [] {
    render::Renderer r(cam, tf);
    std::vector<std::vector<std::uint8_t>> v;
    for (int i = 0; i < 24; ++i) {
      render::RenderRequest q;
      const double h = 1.5 + 0.4 * std::sin(0.26 * i);
      q.target_from_body.R = rotation_from_euler({0.05 * std::sin(0.3 * i), 0.04, 0.02 * i});
      q.target_from_body.p = q.target_from_body.R * Vec3(0.1 * std::sin(0.2 * i), 0.05, -h);
      q.seed = 100 + static_cast<std::uint64_t>(i);
      q.h.paint_dn = 200;
      q.h.deck_dn = 55;
      q.h.clutter_count = 6;
      v.push_back(r.render(q));
    }
    return v;
  }();
  HMarkerSettings s;
  s.detector.tracking = state.range(0) != 0;
  HMarkerEstimator est(cam, std::get<HMarkerTarget>(tf.target), s);
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const auto m = est.process(make_view(imgs[i % imgs.size()], PixelFormat::kGrey, 640, 480), i,
                               static_cast<std::int64_t>(i) * 50'000'000);
    found += m.ok();
    ++i;
  }
  state.counters["found"] = double(found) / double(i);
}
BENCHMARK(BM_SmallMarker)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Issue 19: a 1280×800 camera (the nominal pinhole) over a folding mat (the user's file of
// tests/data/mat), the H from 31 to 550 px, straight down. Arg 0: each frame from scratch
// (acquiring), 1: tracking, 2: marker-free frames (lost: every stage, the small-marker search
// included).
void BM_Mat1280(benchmark::State& state) {
  static const CameraFile cam = load_camera_file(std::string(DECKHAND_SOURCE_DIR) +
                                                 "/config/cameras/uncalibrated-1280x800.toml");
  static const TargetFile tf =
      load_target_file(std::string(DECKHAND_SOURCE_DIR) + "/tests/data/mat/user-mat.toml");
  const bool marker = state.range(0) != 2;
  static std::vector<std::vector<std::uint8_t>> with_h, without_h;
  std::vector<std::vector<std::uint8_t>>& imgs = marker ? with_h : without_h;
  if (imgs.empty()) {
    render::Renderer r(cam, tf);
    for (int i = 0; i < 16; ++i) {
      render::RenderRequest q;
      // H length 31…550 px (log-spaced) under fx = 1000 px: 11 m … 0.62 m.
      const double h_px = 31 * std::pow(550.0 / 31, i / 15.0);
      const double z = 1000 * 0.34 / h_px;
      q.target_from_body.R = rotation_from_euler({0.03 * std::sin(i), 0.02, 0.4 * i});
      q.target_from_body.p = q.target_from_body.R *
                             Vec3(0.1 * z * std::sin(0.7 * i), 0.08 * z * std::cos(0.5 * i), -z);
      q.seed = 300 + static_cast<std::uint64_t>(i);
      q.scene_seed = 30 + static_cast<std::uint64_t>(i);
      q.h.paint_dn = 215;
      q.h.deck_dn = 30;
      q.h.clutter_count = 8;
      q.h.draw_marker = marker;
      q.h.draw_ring = marker;
      imgs.push_back(r.render(q));
    }
  }
  HMarkerSettings s;
  s.detector.tracking = state.range(0) == 1;
  HMarkerEstimator est(cam, std::get<HMarkerTarget>(tf.target), s);
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    // Tracking: each frame four times in a row (the estimator follows a steady H).
    const std::size_t k = state.range(0) == 1 ? (i / 4) % imgs.size() : i % imgs.size();
    const auto m = est.process(make_view(imgs[k], PixelFormat::kGrey, 1280, 800), i,
                               static_cast<std::int64_t>(i) * 50'000'000);
    found += m.ok();
    ++i;
  }
  state.counters["found"] = double(found) / double(i);
}
BENCHMARK(BM_Mat1280)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace deckhand::hmarker
