#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <thread>

#include "core/alloc_counter.h"
#include "core/log.h"

namespace deckhand {
namespace {

std::string read_all(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string out;
  char buf[512];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    out.append(buf, n);
  }
  return out;
}

TEST(Log, FormatsPlaceholdersInOrder) {
  LogRecord r;
  r.format = "frame {} took {} ms on {}{}";
  r.nargs = 3;
  r.args[0] = LogArg::from(std::uint64_t{17});
  r.args[1] = LogArg::from(2.5);
  r.args[2] = LogArg::from("vision");
  EXPECT_EQ(format_record(r), "frame 17 took 2.5 ms on vision");  // missing args print nothing
}

TEST(Log, RealTimeSideNeitherAllocatesNorBlocks) {
  std::FILE* out = std::tmpfile();
  LogDrain drain({}, out);
  LogChannel& ch = drain.make_channel("estimator");
  {
    AllocationScope scope;
    for (int i = 0; i < 100; ++i) {
      ch.log(LogLevel::kWarning, "innovation {} rejected, chi2 {}", i, 12.5);
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
  drain.drain();
  const std::string text = read_all(out);
  EXPECT_NE(text.find("[estimator] innovation 0 rejected, chi2 12.5"), std::string::npos);
  std::fclose(out);
}

TEST(Log, FullRingCountsDropsInsteadOfWaiting) {
  std::FILE* out = std::tmpfile();
  LogDrain drain({}, out);
  LogChannel& ch = drain.make_channel("vision");
  for (std::size_t i = 0; i < LogChannel::kCapacity + 40; ++i) {
    ch.log(LogLevel::kInfo, "x {}", i);
  }
  EXPECT_EQ(ch.dropped(), 40u);
  EXPECT_EQ(drain.dropped_full(), 40u);
  std::fclose(out);
}

TEST(Log, RateLimitPerMessageId) {
  std::FILE* out = std::tmpfile();
  LogDrainOptions o;
  o.burst = 5;
  o.per_second = 0.001;
  LogDrain drain(o, out);
  LogChannel& ch = drain.make_channel("ppm");
  for (int i = 0; i < 50; ++i) {
    ch.log(LogLevel::kError, "clamped channel {}", i);
  }
  ch.log(LogLevel::kError, "another message");
  drain.drain();
  EXPECT_EQ(drain.written(), 6u);  // 5 of the burst + the other message id
  EXPECT_EQ(drain.dropped_rate_limited(), 45u);
  std::fclose(out);
}

TEST(Log, JournaldPrefixCarriesSyslogPriority) {
  std::FILE* out = std::tmpfile();
  LogDrainOptions o;
  o.journald_prefix = true;
  LogDrain drain(o, out);
  LogChannel& ch = drain.make_channel("capture");
  ch.log(LogLevel::kError, "camera stalled");
  ch.log(LogLevel::kDebug, "filtered out at info level");
  drain.drain();
  EXPECT_EQ(read_all(out), "<3>[capture] camera stalled\n");
  std::fclose(out);
}

TEST(Log, ProducerAndDrainOnDifferentThreads) {
  std::FILE* out = std::tmpfile();
  LogDrain drain(
      {.journald_prefix = false, .burst = 1000000, .per_second = 1e6, .max_level = LogLevel::kInfo},
      out);
  LogChannel& ch = drain.make_channel("rt");
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (int i = 0; i < 20000; ++i) {
      ch.log(LogLevel::kInfo, "n {}", i);
    }
    done = true;
  });
  std::size_t written = 0;
  while (!done.load()) {
    written += drain.drain();
  }
  producer.join();
  written += drain.drain();
  EXPECT_EQ(written + ch.dropped(), 20000u);  // every record either written or counted
  std::fclose(out);
}

}  // namespace
}  // namespace deckhand
