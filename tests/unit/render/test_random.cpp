// The generators against independent reference values, and the Gaussian sampler's
// distribution against the normal CDF.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/random.h"

namespace deckhand::render {
namespace {

TEST(Random, SplitMixReferenceValues) {
  // SplitMix64 with seed 0: the published first outputs.
  SplitMix64 sm(0);
  EXPECT_EQ(sm.next(), 0xe220a8397b1dcdafull);
  EXPECT_EQ(sm.next(), 0x6e789e6aa1b965f4ull);
  EXPECT_EQ(sm.next(), 0x06c45d188009454full);
}

TEST(Random, XoshiroMatchesAnIndependentImplementation) {
  // Values from a separate Python implementation of SplitMix64 seeding + xoshiro256**.
  Xoshiro256 x(42);
  EXPECT_EQ(x.next(), 1546998764402558742ull);
  EXPECT_EQ(x.next(), 6990951692964543102ull);
  EXPECT_EQ(x.next(), 12544586762248559009ull);
}

TEST(Random, GaussianSamplerIsStandardNormal) {
  GaussianSampler g(123);
  constexpr int kN = 1'000'000;
  std::vector<double> v(kN);
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  int beyond3 = 0, beyond_tail = 0;
  for (double& x : v) {
    x = g.next();
    m1 += x;
    m2 += x * x;
    m3 += x * x * x;
    m4 += x * x * x * x;
    beyond3 += std::fabs(x) > 3.0;
    beyond_tail += std::fabs(x) > 3.6541528853610088;  // samples from the tail algorithm
  }
  m1 /= kN;
  m2 /= kN;
  m3 /= kN;
  m4 /= kN;
  EXPECT_NEAR(m1, 0.0, 0.005);
  EXPECT_NEAR(m2, 1.0, 0.006);
  EXPECT_NEAR(m3, 0.0, 0.02);
  EXPECT_NEAR(m4, 3.0, 0.05);
  EXPECT_NEAR(beyond3 / double(kN), std::erfc(3.0 / std::sqrt(2.0)), 0.0003);
  EXPECT_NEAR(beyond_tail / double(kN), std::erfc(3.6541528853610088 / std::sqrt(2.0)), 0.00005);
  // Kolmogorov–Smirnov distance to Φ (critical value at 1e6 samples, α = 0.001: 0.00195).
  std::sort(v.begin(), v.end());
  double ks = 0;
  for (int i = 0; i < kN; i += 7) {
    const double cdf = 0.5 * std::erfc(-v[static_cast<std::size_t>(i)] / std::sqrt(2.0));
    ks = std::max(ks, std::fabs(cdf - (i + 0.5) / kN));
  }
  EXPECT_LT(ks, 0.00195);
}

TEST(Random, SameSeedSameStream) {
  GaussianSampler a(5), b(5), c(6);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
  a.reseed(5);
  GaussianSampler d(5);
  EXPECT_EQ(a.next(), d.next());
}

}  // namespace
}  // namespace deckhand::render
