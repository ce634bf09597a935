// The closed-form ruling-pair integrals against brute-force integration of SPEC §3's definition.
#include <gtest/gtest.h>

#include <cmath>

#include "render/random.h"
#include "render/ruling.h"

namespace deckhand::render {
namespace {

// SPEC §3: a ruling is opaque where cos(2π(s − s0)/λ) < 0. u in periods; the bottom ruling is
// seen at u + φ.
double pair_point(double u, double phi) {
  const bool top = std::cos(2 * M_PI * u) >= 0;
  const bool bottom = std::cos(2 * M_PI * (u + phi)) >= 0;
  return top && bottom ? 1.0 : 0.0;
}

double brute_force(double u, double phi, double a, double b, int n) {
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = ((i + 0.5) / n - 0.5) * a + ((j + 0.5) / n - 0.5) * b;
      sum += pair_point(u + x, phi);
    }
  }
  return sum / (double(n) * n);
}

TEST(Ruling, ClosedFormMatchesBruteForceOverTrapezoidalFootprints) {
  Xoshiro256 rng(11);
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const double u = rng.uniform(-50.0, 50.0), phi = rng.uniform(-3.0, 3.0);
    const double a = rng.uniform(0.0, 2.5), b = k % 3 == 0 ? 0.0 : rng.uniform(0.0, 2.5);
    const double ref = brute_force(u, phi, a, b, 300);
    worst = std::max(worst, std::fabs(ruling_pair_transmission(u, phi, a, b) - ref));
  }
  EXPECT_LT(worst, 0.006);  // the brute force's own discretisation error
}

TEST(Ruling, PointLimitAndFringeShape) {
  // No footprint: the definition itself.
  for (double u : {0.0, 0.2, 0.26, 0.5, 0.74, 0.8}) {
    for (double phi : {0.0, 0.1, 0.3, 0.6}) {
      EXPECT_EQ(ruling_pair_transmission(u, phi, 0, 0), pair_point(u, phi)) << u << " " << phi;
    }
  }
  // Whole periods in the footprint: the moiré fringe, a triangle wave 1/2 − |φ| in the phase.
  for (double phi : {0.0, 0.1, 0.25, 0.4, 0.5, 0.9, -0.3}) {
    const double pw = phi - std::round(phi);
    EXPECT_NEAR(ruling_pair_transmission(0.37, phi, 3.0, 0), 0.5 - std::fabs(pw), 1e-12) << phi;
  }
}

TEST(Ruling, FilteredKeepsTheFringeAndDropsWhatTheLensRemoves) {
  const RulingOptics optics(1.1, 2);
  // Carrier far above what the PSF passes (1 px period): only the mean is left.
  EXPECT_DOUBLE_EQ(ruling_pair_filtered(0.3, 0.2, 0.5, 0.0, optics), 0.3);
  // Any carrier: averaging over the carrier's phase returns the fringe value w = 1/2 − |φ|.
  for (double a : {0.05, 0.12, 0.2, 0.3}) {
    double mean = 0;
    constexpr int kN = 4096;
    for (int i = 0; i < kN; ++i) {
      mean += ruling_pair_filtered((i + 0.5) / kN, 0.15, a, 0.02, optics);
    }
    EXPECT_NEAR(mean / kN, 0.35, 1e-9) << a;
  }
  // A well-resolved carrier (40 px period): the exact box average.
  EXPECT_DOUBLE_EQ(ruling_pair_filtered(0.31, 0.1, 0.0125, 0.0, optics),
                   ruling_pair_transmission(0.31, 0.1, 0.0125, 0.0));
  // Sharp optics: the exact box average, aliasing and all.
  const RulingOptics sharp(0.0, 2);
  EXPECT_DOUBLE_EQ(ruling_pair_filtered(0.31, 0.1, 0.4, 0.1, sharp),
                   ruling_pair_transmission(0.31, 0.1, 0.4, 0.1));
}

TEST(Ruling, FilteredFirstHarmonicHasTheBoxResponse) {
  // Below Nyquist, with one harmonic kept, the carrier's half-period swing is 2·A1·sinc(a).
  const RulingOptics optics(1.1, 2);
  const double a = 0.15, w = 0.5;  // φ = 0
  const double hi = ruling_pair_filtered(0.0, 0.0, a, 0.0, optics);
  const double lo = ruling_pair_filtered(0.5, 0.0, a, 0.0, optics);
  const double a1 = 2 * std::sin(M_PI * w) / M_PI;
  const double sinc = std::sin(M_PI * a) / (M_PI * a);
  EXPECT_NEAR(hi - lo, 2 * a1 * sinc, 1e-12);
}

}  // namespace
}  // namespace deckhand::render
