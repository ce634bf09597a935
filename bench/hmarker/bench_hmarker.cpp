// Benchmarks of the H-marker detector stages on cam-pelican frames (752×480 GREY).
#include <benchmark/benchmark.h>

#include "geometry/camera_file.h"
#include "synth_scene.h"
#include "targets/target_file.h"
#include "vision/hmarker/edlines.h"
#include "vision/hmarker/histogram_threshold.h"

namespace deckhand::hmarker {
namespace {

struct Scene {
  CameraFile cam = load_camera_file(DECKHAND_SOURCE_DIR "/config/cameras/cam-pelican.toml");
  HMarkerTarget target = std::get<HMarkerTarget>(
      load_target_file(DECKHAND_SOURCE_DIR "/config/targets/h1.toml").target);
  std::vector<std::uint8_t> pixels;
  ImageView view;
  explicit Scene(double altitude_m) {
    test::SynthRenderer r(cam.model, target);
    Pose body;
    body.R = rotation_from_euler({deg_to_rad(4), deg_to_rad(-6), deg_to_rad(30)});
    body.p = Vec3(0.05, -0.04, -altitude_m);
    test::SynthOptions o;
    o.psf_sigma_px = 1.1;
    o.read_noise_dn = 4;
    o.full_well_e = 10000;
    pixels = r.render(test::camera_from_body_pose(body), o);
    view = make_view(pixels, PixelFormat::kGrey, cam.model.width(), cam.model.height());
  }
};

const Scene& scene(double h) {
  static Scene s18(1.8), s10(1.0), s26(2.6);
  return h < 1.5 ? s10 : (h < 2.2 ? s18 : s26);
}

void BM_EdLines(benchmark::State& state) {
  const Scene& s = scene(state.range(0) / 10.0);
  EdLinesDetector det(s.view.width, s.view.height);
  BoundedVector<LineSegment> segs(4096);
  for (auto _ : state) {
    det.detect(s.view, PixelRect::full(s.view.width, s.view.height), segs);
    benchmark::DoNotOptimize(segs.size());
  }
  state.counters["segments"] = static_cast<double>(segs.size());
}
BENCHMARK(BM_EdLines)->Arg(10)->Arg(18)->Arg(26)->Unit(benchmark::kMillisecond);

void BM_TwoPeakThreshold(benchmark::State& state) {
  const Scene& s = scene(1.8);
  for (auto _ : state) {
    auto r = two_peak_threshold(s.view, PixelRect::full(s.view.width, s.view.height),
                                MarkerPolarity::kLightOnDark, {});
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_TwoPeakThreshold)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace deckhand::hmarker
