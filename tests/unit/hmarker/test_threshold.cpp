#include <gtest/gtest.h>

#include "test_util.h"
#include "vision/hmarker/histogram_threshold.h"

namespace deckhand::hmarker {
namespace {

using test::GreyImage;

TEST(TwoPeakThreshold, MeanOfDeckAndPaintPeaks) {
  GreyImage img(200, 100, 60);
  test::fill_polygon(img, {{20, 20}, {80, 20}, {80, 70}, {20, 70}}, 150);
  test::add_noise(img, 3.0, 7);
  const auto r =
      two_peak_threshold(img.view(), PixelRect::full(200, 100), MarkerPolarity::kLightOnDark, {});
  ASSERT_TRUE(r.bimodal());
  EXPECT_NEAR(r.background_peak_dn, 60, 2);
  EXPECT_NEAR(r.marker_peak_dn, 150, 2);
  EXPECT_NEAR(r.threshold_dn, 105, 2);
  EXPECT_TRUE(is_marker_class(140, r, MarkerPolarity::kLightOnDark));
  EXPECT_FALSE(is_marker_class(70, r, MarkerPolarity::kLightOnDark));
}

TEST(TwoPeakThreshold, DarkOnLightMirrors) {
  GreyImage img(200, 100, 200);
  test::fill_polygon(img, {{20, 20}, {80, 20}, {80, 70}, {20, 70}}, 40);
  test::add_noise(img, 3.0, 8);
  const auto r =
      two_peak_threshold(img.view(), PixelRect::full(200, 100), MarkerPolarity::kDarkOnLight, {});
  ASSERT_TRUE(r.bimodal());
  EXPECT_NEAR(r.background_peak_dn, 200, 2);
  EXPECT_NEAR(r.marker_peak_dn, 40, 2);
  EXPECT_TRUE(is_marker_class(50, r, MarkerPolarity::kDarkOnLight));
  EXPECT_FALSE(is_marker_class(190, r, MarkerPolarity::kDarkOnLight));
}

TEST(TwoPeakThreshold, UnimodalFallsBackToOtsuAndSaysSo) {
  // A smooth ramp has no second peak: the result must say "not bimodal" and still split it.
  GreyImage img(256, 64);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 256; ++x) {
      img.at(x, y) = static_cast<std::uint8_t>(40 + x / 4);
    }
  }
  test::add_noise(img, 2.0, 9);
  const auto r =
      two_peak_threshold(img.view(), PixelRect::full(256, 64), MarkerPolarity::kLightOnDark, {});
  EXPECT_FALSE(r.bimodal());
  EXPECT_EQ(r.method, ThresholdMethod::kOtsu);
  EXPECT_GT(r.threshold_dn, 55);
  EXPECT_LT(r.threshold_dn, 90);
}

TEST(TwoPeakThreshold, MarkerSideModeTooSmallIsNotBimodal) {
  GreyImage img(200, 200, 60);
  img.at(10, 10) = 200;  // a few hot pixels are not a marker mode
  img.at(12, 10) = 200;
  test::add_noise(img, 2.0, 10);
  TwoPeakParams p;
  p.sample_step = 1;
  const auto r =
      two_peak_threshold(img.view(), PixelRect::full(200, 200), MarkerPolarity::kLightOnDark, p);
  EXPECT_FALSE(r.bimodal());
}

TEST(TwoPeakThreshold, FlatImageMarksNothing) {
  GreyImage img(64, 64, 90);
  const auto r =
      two_peak_threshold(img.view(), PixelRect::full(64, 64), MarkerPolarity::kLightOnDark, {});
  EXPECT_EQ(r.method, ThresholdMethod::kFlat);
  EXPECT_FALSE(is_marker_class(90, r, MarkerPolarity::kLightOnDark));
}

TEST(TwoPeakThreshold, OtsuSplitsTwoClasses) {
  Histogram h{};
  h[50] = 1000;
  h[180] = 300;
  const int t = otsu_threshold(h);
  EXPECT_GE(t, 50);
  EXPECT_LT(t, 180);
}

}  // namespace
}  // namespace deckhand::hmarker
