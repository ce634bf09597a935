// The deck-plane fit per depth frame on the bundled PMD-class camera (165 × 120, the paper's
// resolution): the region from the marker (about 40 % of the frame at 1 m) and the whole frame,
// near and far. Frames are rendered once, outside the timing.
#include <benchmark/benchmark.h>

#include <string>

#include "render/depth_renderer.h"
#include "vision/tof/deck_plane.h"

namespace deckhand::tof {
namespace {

struct Fixture {
  DepthCamera cam = load_depth_camera_file(std::string(DECKHAND_SOURCE_DIR) +
                                           "/config/cameras/tof-pmd-165x120.toml");
  HMarkerTarget h1 = std::get<HMarkerTarget>(
      load_target_file(std::string(DECKHAND_SOURCE_DIR) + "/config/targets/h1.toml").target);
  CameraMount mount = CameraMount::spec_default();
};

Pose body_at(double height_m) {
  Pose p;
  p.R = rotation_from_euler({deg_to_rad(6.0), deg_to_rad(-4.0), deg_to_rad(30.0)});
  p.p = Vec3(0.02, -0.01, -height_m);
  return p;
}

void run(benchmark::State& state, double height_m, bool whole_frame) {
  const Fixture f;
  const render::DepthRenderer renderer(f.cam);
  render::DepthRenderRequest req;
  req.target_from_body = body_at(height_m);
  req.scene.invalid_fraction = 0.01;
  const std::vector<std::uint16_t> frame = renderer.render(req);
  const DepthRoi roi = whole_frame ? DepthRoi::window(165, 120, 1.0)
                                   : *roi_from_marker(f.cam, f.mount, req.target_from_body, f.h1);
  DeckPlaneFitter fit(f.cam, f.mount);
  DeckPlane p;
  for (auto _ : state) {
    p = fit.fit(frame, roi);
    benchmark::DoNotOptimize(p);
  }
  state.counters["points"] = p.valid_points;
  state.counters["inliers"] = p.inliers;
  if (!p.ok()) {
    state.SkipWithError("fit failed");
  }
}

void BM_DeckPlaneMarkerRoi_1m(benchmark::State& s) {
  run(s, 1.0, false);
}
void BM_DeckPlaneMarkerRoi_0_5m(benchmark::State& s) {
  run(s, 0.5, false);
}
void BM_DeckPlaneWholeFrame_0_3m(benchmark::State& s) {
  run(s, 0.3, true);
}
void BM_DeckPlaneWholeFrame_2m(benchmark::State& s) {
  run(s, 2.0, true);
}
BENCHMARK(BM_DeckPlaneMarkerRoi_1m)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DeckPlaneMarkerRoi_0_5m)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DeckPlaneWholeFrame_0_3m)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DeckPlaneWholeFrame_2m)->Unit(benchmark::kMicrosecond);

void BM_DepthRender(benchmark::State& state) {
  const Fixture f;
  const render::DepthRenderer renderer(f.cam);
  render::DepthRenderRequest req;
  req.target_from_body = body_at(1.0);
  std::vector<std::uint16_t> frame(165 * 120);
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer.render_into(req, frame));
  }
}
BENCHMARK(BM_DepthRender)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace deckhand::tof
