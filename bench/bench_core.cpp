// Real-time core: SPSC ring throughput and one-way latency between two pinned cores, mailbox
// publish/read cost.
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cstdint>
#include <thread>

#include "core/clock.h"
#include "core/mailbox.h"
#include "core/spsc_ring.h"

namespace {

void pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu % static_cast<int>(std::thread::hardware_concurrency()), &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

// Items per second through a 4096-slot ring, producer on CPU 1, consumer (this thread) on 0.
void BM_SpscThroughput(benchmark::State& state) {
  static deckhand::SpscRing<std::uint64_t, 4096> ring;
  const std::int64_t batch = 1 << 20;
  pin(0);
  for (auto _ : state) {
    std::thread producer([&] {
      pin(1);
      for (std::int64_t i = 0; i < batch;) {
        if (ring.try_push(static_cast<std::uint64_t>(i))) {
          ++i;
        }
      }
    });
    std::uint64_t sum = 0;
    for (std::int64_t i = 0; i < batch;) {
      std::uint64_t v;
      if (ring.try_pop(v)) {
        sum += v;
        ++i;
      }
    }
    producer.join();
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_SpscThroughput)->UseRealTime()->Unit(benchmark::kMillisecond);

// Round trip through two rings (ping-pong), reported per one-way hop.
void BM_SpscOneWayLatency(benchmark::State& state) {
  static deckhand::SpscRing<std::int64_t, 64> ping;
  static deckhand::SpscRing<std::int64_t, 64> pong;
  std::atomic<bool> stop{false};
  pin(0);
  std::thread echo([&] {
    pin(1);
    while (!stop.load(std::memory_order_relaxed)) {
      std::int64_t v;
      if (ping.try_pop(v)) {
        while (!pong.try_push(v)) {
        }
      }
    }
  });
  std::int64_t n = 0;
  for (auto _ : state) {
    while (!ping.try_push(n)) {
    }
    std::int64_t back;
    while (!pong.try_pop(back)) {
    }
    benchmark::DoNotOptimize(back);
    ++n;
  }
  stop.store(true);
  echo.join();
  state.counters["one_way_ns"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 2.0,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SpscOneWayLatency)->UseRealTime();

struct Snapshot {
  double state[24];  // roughly an EKF state + covariance diagonal
};

void BM_MailboxPublish(benchmark::State& state) {
  static deckhand::Mailbox<Snapshot> box;
  Snapshot s{};
  for (auto _ : state) {
    s.state[0] += 1.0;
    box.publish(s);
  }
}
BENCHMARK(BM_MailboxPublish);

void BM_MailboxRead(benchmark::State& state) {
  static deckhand::Mailbox<Snapshot> box;
  box.publish(Snapshot{});
  Snapshot out{};
  for (auto _ : state) {
    box.read(out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_MailboxRead);

// Reader cost while another core publishes continuously (cache-line ping-pong included).
void BM_MailboxReadContended(benchmark::State& state) {
  static deckhand::Mailbox<Snapshot> box;
  std::atomic<bool> stop{false};
  pin(0);
  std::thread writer([&] {
    pin(1);
    Snapshot s{};
    while (!stop.load(std::memory_order_relaxed)) {
      s.state[0] += 1.0;
      box.publish(s);
    }
  });
  Snapshot out{};
  for (auto _ : state) {
    box.read(out);
    benchmark::DoNotOptimize(out);
  }
  stop.store(true);
  writer.join();
}
BENCHMARK(BM_MailboxReadContended)->UseRealTime();

}  // namespace
