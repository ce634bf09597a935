// Moiré estimator speed on one core, 640×480 YUYV renderer frames of MT-1 (issue 4 goals:
// < 0.5 ms per frame with a full-frame light search, < 0.2 ms tracking the previous frame's
// region), and the fixed-point DFT stage against its double-precision twin. Memory: the heap
// the estimator takes at construction (it takes none per frame; see the allocation test).
#include <benchmark/benchmark.h>

#include <memory>

#include "core/alloc_counter.h"
#include "tests/unit/moire/moire_scenes.h"

namespace {

using namespace deckhand;
using namespace deckhand::moire;

struct Setup {
  CameraFile cam = test::cam_moire(PixelFormat::kYuyv);
  TargetFile tf = test::mt1();
  std::vector<std::uint8_t> frame;
  ImageView view;
  std::unique_ptr<MoireEstimator> est;
  std::uint64_t estimator_bytes = 0;

  Setup(double altitude_m, MoireMode mode = MoireMode::kMoire, PixelFormat f = PixelFormat::kYuyv) {
    cam = test::cam_moire(f);
    render::Renderer r(cam, tf);
    render::RenderRequest req;
    // A tilted, yawed view; at 0.33 m only a near-level one keeps all five lights in the frame (at
    // 0.30 m none does: the lights span 480 px, the whole image height).
    req.target_from_body = altitude_m < 0.4 ? test::pose_from(0.005, 0.0, -altitude_m, 1, -1, 90)
                                            : test::pose_from(0.01, -0.01, -altitude_m, 4, -3, 100);
    req.moire.lights = render::random_light_appearance(3, 1.2e-3, 0.3);
    frame = r.render(req);
    view = make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height());
    MoireSettings s;
    s.mode = mode;
    const AllocationCounts before = thread_allocation_counts();
    est = std::make_unique<MoireEstimator>(cam.model, cam.sensor, test::moire_of(tf),
                                           CameraMount::spec_default(), s);
    estimator_bytes = thread_allocation_counts().bytes - before.bytes;
  }
};

double altitude_of(const benchmark::State& st) {
  return static_cast<double>(st.range(0)) / 100.0;
}

void BM_LightSearchFullFrame(benchmark::State& st) {
  Setup s(altitude_of(st));
  LightDetector det(s.cam.model.width(), s.cam.model.height(), s.cam.model.pixel_format());
  std::array<LightBlob, LightDetector::kMaxBlobs> blobs;
  int n = 0;
  for (auto _ : st) {
    n = det.detect(s.view, det.full_frame(), blobs);
    benchmark::DoNotOptimize(n);
  }
  st.counters["blobs"] = n;
}
BENCHMARK(BM_LightSearchFullFrame)->Arg(33)->Arg(60)->Arg(90)->Unit(benchmark::kMicrosecond);

// Pose from a single frame: full-frame light search, PnP, four windows, attitude.
void BM_FrameFullSearch(benchmark::State& st) {
  Setup s(altitude_of(st));
  for (auto _ : st) {
    s.est->reset();
    benchmark::DoNotOptimize(s.est->process(s.view, 0, 0));
  }
  const VisionMeasurement m = s.est->process(s.view, 0, 0);
  st.counters["ok"] = m.ok();
  st.counters["estimator_KiB"] = static_cast<double>(s.estimator_bytes) / 1024.0;
  for (std::size_t i = 0; i < 5; ++i) {
    st.counters[std::string("us_") + std::string(s.est->stage_names()[i])] =
        static_cast<double>(m.stage_ns[i]) * 1e-3;
  }
}
BENCHMARK(BM_FrameFullSearch)->Arg(33)->Arg(60)->Arg(90)->Unit(benchmark::kMicrosecond);

// Steady state: the light search covers last frame's region only.
void BM_FrameTracking(benchmark::State& st) {
  Setup s(altitude_of(st));
  s.est->process(s.view, 0, 0);
  std::uint64_t n = 1;
  for (auto _ : st) {
    benchmark::DoNotOptimize(s.est->process(s.view, n, static_cast<std::int64_t>(n) * 33'333'333));
    ++n;
  }
  const VisionMeasurement m = s.est->process(s.view, n, 0);
  st.counters["tracking"] = (m.flags & kFlagTracking) != 0;
  for (std::size_t i = 0; i < 5; ++i) {
    st.counters[std::string("us_") + std::string(s.est->stage_names()[i])] =
        static_cast<double>(m.stage_ns[i]) * 1e-3;
  }
}
BENCHMARK(BM_FrameTracking)->Arg(33)->Arg(60)->Arg(90)->Unit(benchmark::kMicrosecond);

// What issue 18's integrity adds to a frame: both poses' covariances from the frame's noise
// (lights-only PnP and moiré: light Jacobians, fringe rows, two 6×6 inversions, the body
// Jacobians) and the per-axis cross-check — the same calls process() makes, on its results.
void BM_IntegrityCheck(benchmark::State& st) {
  Setup s(altitude_of(st));
  const VisionMeasurement m = s.est->process(s.view, 0, 0);
  const auto& d = s.est->detail();
  const MoireTarget& mt = test::moire_of(s.tf);
  PlanarPoints pts;
  for (int i = 0; i < kLightCount; ++i) {
    if (d.lights.present[static_cast<std::size_t>(i)]) {
      pts.add(mt.lights[static_cast<std::size_t>(i)].position_m,
              d.lights.normalized[static_cast<std::size_t>(i)]);
    }
  }
  const Pose cfb = invert(CameraMount::spec_default().body_from_camera);
  const double f = s.cam.model.intrinsics().fx;
  for (auto _ : st) {
    const LightInformation lp = light_information(pts, d.pnp.pose);
    Mat6 info = lp.jtj, cov{};
    const double vp = pooled_variance(lp.rss, lp.rows - 6, 0.45 / f, 8);
    for (auto& row : info) {
      for (double& v : row) {
        v /= vp;
      }
    }
    invert6(info, &cov);
    const Mat6 cov_pnp = body_covariance(cov, d.pnp.pose, cfb);
    const LightInformation lm = light_information(pts, d.camera);
    const double vm = pooled_variance(lm.rss, lm.rows - 4, 0.15 / f, 2);
    info = lm.jtj;
    for (auto& row : info) {
      for (double& v : row) {
        v /= vm;
      }
    }
    add_fringe_information(s.est->optics()[kFx], d.model[kFx], d.camera, 0.01, &info);
    add_fringe_information(s.est->optics()[kFy], d.model[kFy], d.camera, 0.01, &info);
    invert6(info, &cov);
    const Mat6 cov_m = body_covariance(cov, d.camera, cfb);
    const Pose pnp_body = compose(Pose{d.pnp.pose.R_TC(), d.pnp.pose.camera_in_target()}, cfb);
    benchmark::DoNotOptimize(cross_check(m.target_from_body, cov_m, pnp_body, cov_pnp, 4.0));
  }
}
BENCHMARK(BM_IntegrityCheck)->Arg(33)->Arg(60)->Arg(90)->Unit(benchmark::kMicrosecond);

void BM_FrameLightsOnlyTracking(benchmark::State& st) {
  Setup s(altitude_of(st), MoireMode::kLightsOnly);
  s.est->process(s.view, 0, 0);
  std::uint64_t n = 1;
  for (auto _ : st) {
    benchmark::DoNotOptimize(s.est->process(s.view, n++, 0));
  }
}
BENCHMARK(BM_FrameLightsOnlyTracking)->Arg(60)->Unit(benchmark::kMicrosecond);

// The window stage alone (four windows: sample + DFT), fixed point vs the double twin, on the
// plans the estimator made for this frame.
void BM_WindowsFixed(benchmark::State& st) {
  Setup s(altitude_of(st));
  s.est->process(s.view, 0, 0);
  const auto& d = s.est->detail();
  const ChannelLut lut = ChannelLut::make(s.cam.sensor.gamma, true, PixelFormat::kYuyv);
  auto sums = std::make_unique<SegmentSums>();
  auto phase = std::make_unique<WindowPhase>();
  WindowPhaseSettings ps;
  int samples = 0;
  for (auto _ : st) {
    for (int w = 0; w < kWindowCount; ++w) {
      sample_window_fixed(s.view, d.plans[static_cast<std::size_t>(w)], SampleChannel::kLuma, lut,
                          sums.get());
      measure_window_phase(d.plans[static_cast<std::size_t>(w)], *sums, ps, phase.get());
      benchmark::DoNotOptimize(phase->phase_turns);
    }
  }
  for (int w = 0; w < kWindowCount; ++w) {
    samples += d.plans[static_cast<std::size_t>(w)].segment_count() * kSegmentSamples;
  }
  st.counters["samples"] = samples;
}
BENCHMARK(BM_WindowsFixed)->Arg(33)->Arg(60)->Arg(90)->Unit(benchmark::kMicrosecond);

void BM_WindowsDouble(benchmark::State& st) {
  Setup s(altitude_of(st));
  s.est->process(s.view, 0, 0);
  const auto& d = s.est->detail();
  auto sums = std::make_unique<SegmentSumsF>();
  for (auto _ : st) {
    for (int w = 0; w < kWindowCount; ++w) {
      sample_window_double(s.view, d.plans[static_cast<std::size_t>(w)], SampleChannel::kLuma,
                           s.cam.sensor.gamma, true, sums.get());
      benchmark::DoNotOptimize(reference_window_phase(d.plans[static_cast<std::size_t>(w)], *sums,
                                                      d.phases[static_cast<std::size_t>(w)],
                                                      DcHandling::kLeastSquares));
    }
  }
}
BENCHMARK(BM_WindowsDouble)->Arg(33)->Arg(60)->Arg(90)->Unit(benchmark::kMicrosecond);

}  // namespace
