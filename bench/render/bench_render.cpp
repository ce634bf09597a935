// Renderer speed (issue 3: a 640×480 MT-1 frame with 2×2 supersampling in under 20 ms on one
// core, to run inside the closed-loop simulator) and its stages. Figures: docs/performance.md.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "render/pose_math.h"
#include "render/random.h"
#include "render/renderer.h"
#include "render/sensor.h"

namespace {

using namespace deckhand;
using namespace deckhand::render;

CameraFile camera(const char* name) {
  return load_camera_file(std::string(DECKHAND_SOURCE_DIR "/config/cameras/") + name + ".toml");
}
TargetFile target(const char* name) {
  return load_target_file(std::string(DECKHAND_SOURCE_DIR "/config/targets/") + name + ".toml");
}

// MT-1 on cam-moire (640×480 YUYV), level at the given altitude [mm], noise on.
void BM_RenderMt1(benchmark::State& state) {
  Renderer r(camera("cam-moire"), target("mt1"));
  std::vector<std::uint8_t> out(r.frame_bytes());
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.01, -0.01, -state.range(0) / 1000.0, 3, -2, 15);
  req.supersample = static_cast<int>(state.range(1));
  req.moire.lights = random_light_appearance(1, 0.001, 0.2);
  r.render_into(req, out);
  std::uint64_t seed = 1;
  for (auto _ : state) {
    req.seed = ++seed;
    benchmark::DoNotOptimize(r.render_into(req, out));
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderMt1)
    ->ArgNames({"alt_mm", "ss"})
    ->Args({500, 2})
    ->Args({300, 2})
    ->Args({900, 2})
    ->Args({500, 1})
    ->Args({500, 3})
    ->Unit(benchmark::kMillisecond);

// MT-1 with motion blur: 0.1 m/s and 20°/s over the 8 ms exposure.
void BM_RenderMt1MotionBlur(benchmark::State& state) {
  Renderer r(camera("cam-moire"), target("mt1"));
  std::vector<std::uint8_t> out(r.frame_bytes());
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.0, 0.0, -0.5, 3, -2, 15);
  req.target_from_body_end = pose_from_xyz_rpy_deg(0.0004, 0.0, -0.5, 3, -2, 15.08);
  RenderStats st = r.render_into(req, out);
  for (auto _ : state) {
    benchmark::DoNotOptimize(r.render_into(req, out));
  }
  state.counters["time_samples"] = st.time_samples;
}
BENCHMARK(BM_RenderMt1MotionBlur)->Unit(benchmark::kMillisecond);

// H-1 on cam-pelican (752×480 GREY) at 1.6 m, with and without the realism options.
void BM_RenderH1(benchmark::State& state) {
  Renderer r(camera("cam-pelican"), target("h1"));
  std::vector<std::uint8_t> out(r.frame_bytes());
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.05, -0.03, -1.6, 4, -3, 30);
  if (state.range(0) != 0) {
    req.h.occluders = {{Vec2(0, 0), Vec2(0.1, 0), Vec2(0.1, 0.12), Vec2(0, 0.1)}};
    req.h.occluder_height_m = 0.3;
    req.h.clutter_count = 20;
    req.h.wear = 0.5;
    req.h.rain_streaks = 10;
    req.h.glare_strength = 0.5;
    req.h.glare_center_px = Vec2(500, 100);
    req.h.glare_radius_px = 80;
    req.h.illumination_gradient = 0.3;
  }
  r.render_into(req, out);
  for (auto _ : state) {
    benchmark::DoNotOptimize(r.render_into(req, out));
  }
}
BENCHMARK(BM_RenderH1)->ArgName("realism")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RendererConstruction(benchmark::State& state) {
  const CameraFile cam = camera("cam-moire");
  const TargetFile tgt = target("mt1");
  for (auto _ : state) {
    // A new camera each time (another principal point) so the shared ray table is rebuilt.
    CameraFile c = cam;
    c.model = CameraModel(c.model.name(), c.model.width(), c.model.height(), c.model.pixel_format(),
                          {600, 600, 319.5 + 1e-9 * static_cast<double>(state.iterations()), 239.5},
                          c.model.distortion());
    Renderer r(c, tgt);
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_RendererConstruction)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_GaussianSample(benchmark::State& state) {
  GaussianSampler g(1);
  double sum = 0;
  for (auto _ : state) {
    sum += g.next();
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_GaussianSample);

// The sensor chain on a 640×480 RGB frame: PSF on three planes, then ADC/curve/noise/YUYV.
void BM_SensorChain(benchmark::State& state) {
  SensorModel s = camera("cam-moire").sensor;
  SensorChain chain(s, 640, 480);
  std::vector<float> planes(3 * 640 * 480);
  Xoshiro256 rng(3);
  for (float& v : planes) {
    v = static_cast<float>(rng.uniform());
  }
  std::vector<std::uint8_t> out(640 * 480 * 2);
  GaussianSampler g(1);
  const std::size_t plane = 640 * 480;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      for (int c = 0; c < 3; ++c) {
        chain.blur(std::span<float>(planes).subspan(c * plane, plane));
      }
    } else {
      benchmark::DoNotOptimize(
          chain.encode(planes, 3, 1.0, PixelFormat::kYuyv, state.range(0) == 2, g, out));
    }
  }
}
BENCHMARK(BM_SensorChain)
    ->ArgName("stage")  // 0: PSF, 1: encode without noise, 2: encode with noise
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

}  // namespace
