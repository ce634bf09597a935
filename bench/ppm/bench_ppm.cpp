// Trainer-port path: the GPIO emitter's edge error (sleep + busy-wait + line set, against the
// intended edge time) and the per-frame cost of mapping and encoding for each emitter.
//
// The edge error is measured on a real gpiochip when DECKHAND_BENCH_GPIOCHIP=/dev/gpiochipN
// (and DECKHAND_BENCH_GPIO_LINE, default 0) is set; otherwise on a line whose set() does
// nothing, which isolates what the kernel's timers and scheduling contribute.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "core/clock.h"
#include "drivers/ppm/file_emitter.h"
#include "drivers/ppm/gpio_emitter.h"
#include "rc/encoder_link.h"
#include "rc/sbus_codec.h"
#include "rc/stick_mapper.h"

namespace {

using namespace deckhand;

class NullLine final : public GpioLine {
 public:
  int set(int) noexcept override { return 0; }
};

ChannelFrame test_frame() {
  ChannelFrame f;
  f.count = 8;
  f.width_ns = {1'500'000, 1'234'500, 1'000'000, 1'750'000,
                2'000'000, 1'100'000, 1'900'000, 1'500'000};
  return f;
}

void edge_error(benchmark::State& state, std::unique_ptr<GpioLine> line) {
  const PpmTiming timing;
  const std::int64_t spin_ns = state.range(0) * 1000;
  GpioEmitter e(std::move(line), timing, spin_ns);
  const ChannelFrame f = test_frame();
  std::int64_t start = monotonic_ns() + 2'000'000;
  for (auto _ : state) {
    e.emit(f, start);
    start += timing.period_ns;
  }
  const EmitterStats s = e.stats();
  state.counters["edges"] = static_cast<double>(s.edge_error.count());
  state.counters["err_mean_us"] = s.edge_error.mean_ns() / 1e3;
  state.counters["err_p50_us"] = static_cast<double>(s.edge_error.quantile_ns(0.5)) / 1e3;
  state.counters["err_p99_us"] = static_cast<double>(s.edge_error.quantile_ns(0.99)) / 1e3;
  state.counters["err_max_us"] = static_cast<double>(s.edge_error.max_ns()) / 1e3;
  state.counters["late_edges"] = static_cast<double>(s.late_edges);
}

// Argument: busy-wait margin before each edge, µs (0 = clock_nanosleep only).
void BM_GpioEdgeErrorNullLine(benchmark::State& state) {
  edge_error(state, std::make_unique<NullLine>());
}
BENCHMARK(BM_GpioEdgeErrorNullLine)->Arg(0)->Arg(50)->Arg(150)->Iterations(200)->UseRealTime();

// The same at SCHED_FIFO 80, as dh-ppm runs (needs CAP_SYS_NICE; reported as an error without).
void BM_GpioEdgeErrorNullLineFifo(benchmark::State& state) {
  sched_param old{};
  int old_policy = 0;
  pthread_getschedparam(pthread_self(), &old_policy, &old);
  sched_param p{};
  p.sched_priority = 80;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0) {
    state.SkipWithError("SCHED_FIFO not permitted here");
    return;
  }
  edge_error(state, std::make_unique<NullLine>());
  pthread_setschedparam(pthread_self(), old_policy, &old);
}
BENCHMARK(BM_GpioEdgeErrorNullLineFifo)->Arg(0)->Arg(150)->Iterations(200)->UseRealTime();

void BM_GpioEdgeErrorChip(benchmark::State& state) {
  const char* chip = std::getenv("DECKHAND_BENCH_GPIOCHIP");
  if (chip == nullptr) {
    state.SkipWithError("no gpiochip on this machine: set DECKHAND_BENCH_GPIOCHIP=/dev/gpiochipN");
    return;
  }
  const char* line_env = std::getenv("DECKHAND_BENCH_GPIO_LINE");
  std::string error;
  auto line = GpioChipLine::open(chip, line_env ? std::atoi(line_env) : 0, 0, &error);
  if (!line) {
    state.SkipWithError(error.c_str());
    return;
  }
  edge_error(state, std::move(line));
}
BENCHMARK(BM_GpioEdgeErrorChip)->Arg(150)->Iterations(200)->UseRealTime();

void BM_StickMapperMap(benchmark::State& state) {
  StickMapper m(default_ppm_config());
  TransmitterInputs c;
  ChannelFrame f;
  double x = 0.0;
  for (auto _ : state) {
    c.roll = x;
    x = x > 1.0 ? -1.0 : x + 0.001;
    m.map(c, f);
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_StickMapperMap);

void BM_EncoderChannelsPacket(benchmark::State& state) {
  std::string why;
  EncoderLink link(*EncoderLink::make_config(default_ppm_config(), &why));
  EncoderLink::Packet p{};
  const ChannelFrame f = test_frame();
  for (auto _ : state) {
    benchmark::DoNotOptimize(link.channels_packet(f, p));
  }
}
BENCHMARK(BM_EncoderChannelsPacket);

void BM_SbusEncode(benchmark::State& state) {
  SbusFrame out{};
  const ChannelFrame f = test_frame();
  for (auto _ : state) {
    encode_sbus(f, 0, out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_SbusEncode);

void BM_FileEmitterFrame(benchmark::State& state) {
  FileEmitter e(::open("/dev/null", O_WRONLY | O_CLOEXEC), PpmTiming{});
  const ChannelFrame f = test_frame();
  std::int64_t t = 0;
  for (auto _ : state) {
    e.emit(f, t);
    t += 22'500'000;
  }
}
BENCHMARK(BM_FileEmitterFrame);

}  // namespace
