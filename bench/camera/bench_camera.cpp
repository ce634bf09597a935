// Per-frame cost of the capture driver itself: one V4l2Camera::next() that dequeues a buffer,
// accounts its sequence number and timestamp, lends it as a FrameRef, and (on the next call)
// takes it back and re-queues it. The device is the unit tests' scripted fake with a 16x8 GREY
// image, so its ioctls cost almost nothing and the figure is the driver's own overhead; the
// kernel's DQBUF/QBUF/poll cost comes on top on a real camera.
#include <benchmark/benchmark.h>
#include <linux/videodev2.h>

#include "drivers/camera/sequence_tracker.h"
#include "drivers/camera/v4l2_camera.h"
#include "fake_v4l2_device.h"

namespace {

using deckhand::camera::CaptureEventKind;
using deckhand::camera::CaptureSettings;
using deckhand::camera::V4l2Camera;
using deckhand::camera::testing::FakeV4l2Device;

void BM_CaptureStep(benchmark::State& state) {
  FakeV4l2Device dev;
  V4l2Camera cam(dev);
  CaptureSettings s;
  s.device = dev.config().path;
  s.fourcc = V4L2_PIX_FMT_GREY;
  s.width_px = 16;
  s.height_px = 8;
  s.buffers = static_cast<int>(state.range(0));
  if (!cam.start(s).ok()) {
    state.SkipWithError("start failed");
    return;
  }
  std::int64_t frames = 0;
  for (auto _ : state) {
    dev.produce();
    auto e = cam.next();
    frames += e.kind == CaptureEventKind::kFrame ? 1 : 0;
    benchmark::DoNotOptimize(e.frame.bytes().data());
  }
  state.counters["frames"] = static_cast<double>(frames);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CaptureStep)->Arg(2)->Arg(4)->Arg(16);

void BM_SequenceTracker(benchmark::State& state) {
  deckhand::camera::SequenceTracker t;
  std::uint32_t seq = 1000;
  for (auto _ : state) {
    seq += (seq & 63u) == 0 ? 2u : 1u;  // a drop now and then
    benchmark::DoNotOptimize(t.observe(seq));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SequenceTracker);

}  // namespace
