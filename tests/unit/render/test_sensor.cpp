// The photometric chain: PSF, ADC + curve, noise statistics, BT.601 YUYV.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "render/random.h"
#include "render/sensor.h"

namespace deckhand::render {
namespace {

SensorModel model(double gamma, double read, double psf) {
  SensorModel s;
  s.gamma = gamma;
  s.read_noise_dn = read;
  s.psf_sigma_px = psf;
  s.full_well_e = 6000;
  return s;
}

TEST(Sensor, PsfIsANormalisedGaussianOfTheConfiguredWidth) {
  const int W = 41, H = 41;
  SensorChain chain(model(1, 0, 1.1), W, H);
  std::vector<float> img(W * H, 0.0f);
  img[20 * W + 20] = 1.0f;
  chain.blur(img);
  double sum = 0, m2x = 0, m2y = 0;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const double v = img[y * W + x];
      sum += v;
      m2x += v * (x - 20) * (x - 20);
      m2y += v * (y - 20) * (y - 20);
      EXPECT_NEAR(v, img[(40 - y) * W + (40 - x)], 1e-7);  // symmetric: no centroid shift
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_NEAR(std::sqrt(m2x / sum), 1.1, 0.01);
  EXPECT_NEAR(std::sqrt(m2y / sum), 1.1, 0.01);
  // A flat field stays flat (edges clamp, they do not darken).
  std::vector<float> flat(W * H, 0.4f);
  chain.blur(flat);
  for (float v : flat) {
    EXPECT_NEAR(v, 0.4f, 1e-6f);
  }
}

TEST(Sensor, CurveWithoutNoise) {
  const int W = 64, H = 1;
  GaussianSampler g(1);
  for (double gamma : {1.0, 2.2}) {
    SensorChain chain(model(gamma, 5, 0), W, H);
    std::vector<float> img(W);
    for (int i = 0; i < W; ++i) {
      img[i] = static_cast<float>(i / 63.0);
    }
    std::vector<std::uint8_t> out(W);
    EXPECT_EQ(chain.encode(img, 1, 1.0, PixelFormat::kGrey, false, g, out), 0u);
    for (int i = 0; i < W; ++i) {
      const double expected = 255.0 * std::pow(i / 63.0, 1.0 / gamma);
      // 12-bit ADC, then rounding to 8 bit: within half a DN plus the ADC step's effect.
      EXPECT_NEAR(out[i], expected, gamma == 1.0 ? 0.6 : 1.6) << "gamma " << gamma << " x " << i;
    }
    // Exposure gain scales before the ADC; above full scale clips and is counted.
    EXPECT_EQ(chain.encode(img, 1, 2.0, PixelFormat::kGrey, false, g, out), 32u);
    EXPECT_EQ(out[63], 255);
  }
}

TEST(Sensor, NoiseHasTheModelledSigma) {
  const int W = 500, H = 400;
  const double read = 5.0, full_well = 6000;
  for (double gamma : {1.0, 2.2}) {
    SensorModel s = model(gamma, read, 0);
    s.full_well_e = full_well;
    SensorChain chain(s, W, H);
    GaussianSampler g(99);
    for (double x : {0.05, 0.3, 0.7}) {
      std::vector<float> img(W * H, static_cast<float>(x));
      std::vector<std::uint8_t> out(W * H);
      chain.encode(img, 1, 1.0, PixelFormat::kGrey, true, g, out);
      double m = 0, m2 = 0;
      for (std::uint8_t v : out) {
        m += v;
        m2 += double(v) * v;
      }
      m /= out.size();
      const double sd = std::sqrt(m2 / out.size() - m * m);
      const double mean_expected = 255.0 * std::pow(x, 1.0 / gamma);
      const double slope = 255.0 / gamma * std::pow(x, 1.0 / gamma - 1.0);
      const double shot = slope * std::sqrt(x / full_well);
      // Quantisation adds 1/12 DN² of variance.
      const double sd_expected = std::sqrt(read * read + shot * shot + 1.0 / 12.0);
      EXPECT_NEAR(m, mean_expected, 0.35) << gamma << " " << x;
      EXPECT_NEAR(sd, sd_expected, 0.03 * sd_expected) << gamma << " " << x;
    }
  }
}

TEST(Sensor, YuyvIsBt601LimitedRange) {
  // The integer coefficients against the real-valued BT.601 equations (limited range).
  Xoshiro256 rng(3);
  for (int k = 0; k < 100000; ++k) {
    const int r0 = static_cast<int>(rng.next() % 256), g0 = static_cast<int>(rng.next() % 256),
              b0 = static_cast<int>(rng.next() % 256);
    const int r1 = static_cast<int>(rng.next() % 256), g1 = static_cast<int>(rng.next() % 256),
              b1 = static_cast<int>(rng.next() % 256);
    const double y = 16 + (65.481 * r0 + 128.553 * g0 + 24.966 * b0) / 255.0;
    const double rm = (r0 + r1) / 2.0, gm = (g0 + g1) / 2.0, bm = (b0 + b1) / 2.0;
    const double cb = 128 + (-37.797 * rm - 74.203 * gm + 112.0 * bm) / 255.0;
    const double cr = 128 + (112.0 * rm - 93.786 * gm - 18.214 * bm) / 255.0;
    EXPECT_NEAR(bt601_y(r0, g0, b0), y, 1.0);
    EXPECT_NEAR(bt601_u_pair(r0 + r1, g0 + g1, b0 + b1), cb, 1.0);
    EXPECT_NEAR(bt601_v_pair(r0 + r1, g0 + g1, b0 + b1), cr, 1.0);
  }
  EXPECT_EQ(bt601_y(0, 0, 0), 16);
  EXPECT_EQ(bt601_y(255, 255, 255), 235);
  EXPECT_EQ(bt601_u_pair(0, 0, 510), 240);
  EXPECT_EQ(bt601_v_pair(510, 0, 0), 240);
}

}  // namespace
}  // namespace deckhand::render
