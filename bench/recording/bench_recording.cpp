// The Recorder's producer side (what the capture and IMU threads pay per item) and the writer's
// sustained frame rate to the build directory's disk.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <thread>
#include <vector>

#include "recording/recorder.h"

namespace {

using deckhand::PixelFormat;
using deckhand::recording::Recorder;
using deckhand::recording::RecorderSettings;

RecorderSettings settings(int w, int h) {
  RecorderSettings s;
  s.out_dir = std::filesystem::temp_directory_path() / "deckhand_bench_recording";
  s.format = PixelFormat::kYuyv;
  s.width = w;
  s.height = h;
  return s;
}

// push_imu: one ring slot; the writer drains concurrently.
void BM_PushImu(benchmark::State& state) {
  Recorder r(settings(16, 16));
  deckhand::recording::RecorderImuSample s;
  for (auto _ : state) {
    ++s.t_ns;
    benchmark::DoNotOptimize(r.push_imu(s));
  }
  r.stop();
  state.counters["dropped"] = static_cast<double>(r.stats().imu_dropped);
}
BENCHMARK(BM_PushImu);

// push_frame(ImageView): the copy into a recorder buffer (640x480 YUYV = 614 kB) is the cost;
// frames the writer could not keep up with are dropped (counted) rather than waited for.
void BM_PushFrameCopy(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  Recorder r(settings(w, h));
  std::vector<std::uint8_t> img(deckhand::frame_bytes(PixelFormat::kYuyv, w, h), 0x80);
  const auto v = deckhand::make_view(img, PixelFormat::kYuyv, w, h);
  std::uint64_t seq = 0;
  for (auto _ : state) {
    ++seq;
    benchmark::DoNotOptimize(r.push_frame(v, seq, static_cast<std::int64_t>(seq)));
    // Paced at 1 ms (untimed) so the writer keeps up mostly; the timed part is the push.
    state.PauseTiming();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    state.ResumeTiming();
  }
  r.stop();
  const auto st = r.stats();
  state.counters["written"] = static_cast<double>(st.frames_written);
  state.counters["dropped"] = static_cast<double>(st.frames_dropped);
  state.SetBytesProcessed(static_cast<std::int64_t>(st.bytes_written));
}
BENCHMARK(BM_PushFrameCopy)->Args({640, 480})->Unit(benchmark::kMicrosecond)->Iterations(600);

}  // namespace
