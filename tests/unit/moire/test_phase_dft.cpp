// The single-point DFT stage on synthetic fringe signals: fixed point against the double
// reference and against the true phase, and the DC-leak comparison behind the default.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "vision/moire/phase_dft.h"

namespace deckhand::moire {
namespace {

enum class Wave { kCosine, kTriangle };

// The moiré of two 50 % rulings in linear light: a triangle wave, fundamental at phase 0.
double wave(Wave w, double x) {
  if (w == Wave::kCosine) {
    return std::cos(x);
  }
  const double t = std::remainder(x, 2.0 * kDetPi) / kDetPi;  // (-1, 1]
  return 1.0 - 2.0 * std::abs(t);
}

struct Signal {
  DftSums fixed;
  DftSumsF exact;
};

// n samples over `fringes` periods of the reference; the fringe has phase `phi` against it.
Signal make(int n, double fringes, double phi, double mean, double amp, Wave w, double noise,
            std::uint64_t seed, double chirp = 0.0) {
  Signal s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  for (int j = 0; j < n; ++j) {
    const double t = static_cast<double>(j) / n;
    const double theta = 2.0 * kDetPi * fringes * t + 0.3;
    const double true_phase = theta + phi + chirp * (t - 0.5) * (t - 0.5);
    const double v = mean + amp * wave(w, true_phase) + g(rng);
    const int vi = static_cast<int>(std::lround(std::clamp(v, 0.0, 32000.0)));
    s.fixed.add(vi, turns_from_rad(theta));
    s.exact.add(vi, theta);
  }
  return s;
}

double phase_error(double got, double truth) {
  return std::abs(std::remainder(got - truth, 2.0 * kDetPi));
}

double fixed_rad(const DftSums& s, DcHandling dc) {
  const FixedPhaseResult r = solve_phase_fixed(s, dc);
  EXPECT_TRUE(r.valid);
  return rad_from_turns(static_cast<Turns>(r.phase_turns));
}

TEST(PhaseDft, FixedAgreesWithDoubleWithin5mrad) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uphi(-kDetPi, kDetPi), uf(0.7, 6.0);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const double phi = uphi(rng), fr = uf(rng);
    const int n = 64 + static_cast<int>(rng() % 2400);
    const Signal s =
        make(n, fr, phi, 2000, 900 + 600 * (i % 3), i % 2 ? Wave::kTriangle : Wave::kCosine, 30.0,
             static_cast<std::uint64_t>(i));
    for (DcHandling dc : {DcHandling::kNone, DcHandling::kMeanRemoval, DcHandling::kLeastSquares}) {
      const double f = fixed_rad(s.fixed, dc);
      const double d = solve_phase_double(s.exact, dc);
      ASSERT_TRUE(std::isfinite(d));
      worst = std::max(worst, phase_error(f, d));
    }
  }
  EXPECT_LT(worst, 0.005);
  std::printf("fixed vs double, worst over 6000 fits: %.2e rad\n", worst);
}

TEST(PhaseDft, LeastSquaresRecoversPhaseBelowOneFringe) {
  // 0.6 fringe: the coarse window at 0.9 m on the short axis.
  for (double phi = -3.0; phi < 3.0; phi += 0.25) {
    const Signal s = make(300, 0.6, phi, 1500, 700, Wave::kCosine, 0.0, 1);
    EXPECT_LT(phase_error(fixed_rad(s.fixed, DcHandling::kLeastSquares), phi), 2e-3) << phi;
  }
}

TEST(PhaseDft, TooShortASpanIsInvalid) {
  const Signal s = make(200, 0.05, 0.4, 1500, 700, Wave::kCosine, 0.0, 1);
  EXPECT_FALSE(solve_phase_fixed(s.fixed, DcHandling::kLeastSquares).valid);
  EXPECT_TRUE(std::isnan(solve_phase_double(s.exact, DcHandling::kLeastSquares)));
}

// The DC-leak measurement quoted in docs/moire.md: worst phase bias over φ for each estimator
// at non-integer fringe counts, no noise, DC twice the amplitude (a backlit window's mean is
// about that). Least squares must be the best everywhere and exact for a cosine.
TEST(PhaseDft, DcLeakLeastSquaresBeatsMeanRemovalBeatsPlain) {
  std::printf("fringes | plain      | mean-rem.  | least-sq.  (worst |bias| rad; cos / tri)\n");
  for (double fr : {0.6, 0.9, 1.3, 1.8, 2.5, 3.7, 5.4}) {
    double worst[3][2] = {};
    for (int wv = 0; wv < 2; ++wv) {
      for (double phi = -3.1; phi < 3.1; phi += 0.05) {
        const Signal s =
            make(400, fr, phi, 1400, 700, wv ? Wave::kTriangle : Wave::kCosine, 0.0, 1);
        int k = 0;
        for (DcHandling dc :
             {DcHandling::kNone, DcHandling::kMeanRemoval, DcHandling::kLeastSquares}) {
          worst[k][wv] = std::max(worst[k][wv], phase_error(fixed_rad(s.fixed, dc), phi));
          ++k;
        }
      }
    }
    std::printf("%7.1f | %.4f/%.4f | %.4f/%.4f | %.4f/%.4f\n", fr, worst[0][0], worst[0][1],
                worst[1][0], worst[1][1], worst[2][0], worst[2][1]);
    EXPECT_LT(worst[2][0], 2e-3) << fr;  // exact model: only quantisation left
    EXPECT_LE(worst[2][0], worst[1][0] + 1e-4) << fr;
    EXPECT_LE(worst[1][0], worst[0][0] + 1e-4) << fr;
    if (fr > 1.0) {
      EXPECT_LT(worst[2][1], 0.03) << fr;  // triangle harmonics leak a little
    }
  }
}

TEST(PhaseDft, NoiseGivesUnbiasedPhaseWithPredictedSpread) {
  const double phi = 1.1;
  double sum = 0, sum2 = 0;
  const int trials = 400;
  for (int i = 0; i < trials; ++i) {
    const Signal s = make(600, 2.3, phi, 1500, 500, Wave::kCosine, 50.0, 100 + i);
    const double e =
        std::remainder(fixed_rad(s.fixed, DcHandling::kLeastSquares) - phi, 2 * kDetPi);
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / trials, sd = std::sqrt(sum2 / trials - mean * mean);
  const double predicted = 50.0 / (500.0 * std::sqrt(600 / 2.0));  // σ/(A√(N/2))
  EXPECT_LT(std::abs(mean), 3 * predicted / std::sqrt(trials) + 3e-4);
  EXPECT_NEAR(sd, predicted, 0.2 * predicted);
}

TEST(PhaseDft, SumsAreAdditive) {
  const Signal a = make(100, 1.0, 0.5, 1500, 600, Wave::kCosine, 10.0, 5);
  const Signal b = make(100, 1.0, 0.5, 1500, 600, Wave::kCosine, 10.0, 6);
  DftSums ab = a.fixed;
  ab.add(b.fixed);
  EXPECT_EQ(ab.n, 200);
  EXPECT_EQ(ab.svc, a.fixed.svc + b.fixed.svc);
  const FitQuality q = fit_quality(ab);
  EXPECT_NEAR(q.amplitude, 600, 30);
  EXPECT_NEAR(q.mean, 1500, 10);
  EXPECT_NEAR(q.residual_rms, 10, 3);
}

}  // namespace
}  // namespace deckhand::moire
