#include <gtest/gtest.h>

#include "core/latency_histogram.h"

namespace deckhand {
namespace {

TEST(LatencyHistogram, StatsAndQuantiles) {
  LatencyHistogram h;
  for (int us = 1; us <= 100; ++us) {
    h.add(us * 1000 - 500);  // 0.5 .. 99.5 µs, one per 1 µs bin
  }
  EXPECT_EQ(h.count(), 100u);
  EXPECT_EQ(h.min_ns(), 500);
  EXPECT_EQ(h.max_ns(), 99'500);
  EXPECT_NEAR(h.mean_ns(), 50'000, 1e-6);
  EXPECT_EQ(h.quantile_ns(0.5), 50'000);  // upper edge of the 50th bin
  EXPECT_EQ(h.quantile_ns(0.99), 99'000);
  EXPECT_EQ(h.quantile_ns(1.0), 99'500);  // clamped to max
}

TEST(LatencyHistogram, LogBinsBoundTheValueWithinAnEighthOctave) {
  for (std::int64_t v : {100'000LL, 150'000LL, 1'000'000LL, 7'777'777LL, 2'000'000'000LL}) {
    const int b = LatencyHistogram::bin_of(v);
    const std::int64_t upper = LatencyHistogram::bin_upper_ns(b);
    EXPECT_GT(upper, v);
    EXPECT_LE(static_cast<double>(upper), static_cast<double>(v) * 1.126) << v;
  }
  EXPECT_EQ(LatencyHistogram::bin_of(INT64_MAX), LatencyHistogram::kBins - 1);
  EXPECT_EQ(LatencyHistogram::bin_of(-5), 0);
}

TEST(LatencyHistogram, MergeAddsCounts) {
  LatencyHistogram a, b;
  a.add(10'000);
  b.add(20'000);
  b.add(5'000);
  a.merge(b);
  EXPECT_EQ(a.count(), 3u);
  EXPECT_EQ(a.min_ns(), 5'000);
  EXPECT_EQ(a.max_ns(), 20'000);
}

}  // namespace
}  // namespace deckhand
