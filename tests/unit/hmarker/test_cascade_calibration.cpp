// The cascade calibration (vision/hmarker/cascade_calibration.h, calibration/render_calibration.h):
// the curve fit recovers exact constants, the segment labelling, calibrated constants that
// pass the true H through layers 1–3 on held-out renders, determinism, and the cascade file
// round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "config/toml_reader.h"
#include "geometry/camera_file.h"
#include "targets/target_file.h"
#include "vision/hmarker/calibration/render_calibration.h"
#include "vision/hmarker/cascade_calibration.h"
#include "vision/hmarker/hmarker_settings.h"

namespace deckhand::hmarker {
namespace {

const std::string kSrc = DECKHAND_SOURCE_DIR;

std::vector<double> altitudes(double lo, double hi, int n) {
  std::vector<double> h;
  for (int i = 0; i < n; ++i) {
    h.push_back(lo + (hi - lo) * i / (n - 1));
  }
  return h;
}

void expect_recovers(double a, double b, double c) {
  const std::vector<double> h = altitudes(0.8, 3.0, 12);
  std::vector<double> y;
  for (double v : h) {
    y.push_back(a / (v + b) + c);
  }
  const CurveFit f = fit_cascade_curve(h, y);
  EXPECT_NEAR(f.curve.a, a, 1e-6 * std::abs(a) + 1e-9) << a << " " << b << " " << c;
  EXPECT_NEAR(f.curve.b, b, 1e-6 * (1 + std::abs(b)));
  EXPECT_NEAR(f.curve.c, c, 1e-6 * (1 + std::abs(c)));
  EXPECT_LT(f.rms, 1e-8);
  EXPECT_EQ(f.samples, 12);
}

TEST(CascadeCurveFit, RecoversExactConstants) {
  expect_recovers(71.8, -0.4291, 22.0);  // Lin et al.'s eps (eq. 3)
  expect_recovers(606.9, 0.2071, 0.0);   // eq. 5
  expect_recovers(-40.0, 1.5, 90.0);     // rising with the altitude
  expect_recovers(290.0, 3.117, 0.0);    // eq. 4: nearly a straight line over 0.8–3 m
}

TEST(CascadeCurveFit, LeastSquaresOnNoisySamples) {
  // Alternating ±1 on an exact curve: the fit cannot do worse than the curve itself (RMS 1).
  const std::vector<double> h = altitudes(0.8, 3.0, 24);
  std::vector<double> y;
  for (std::size_t i = 0; i < h.size(); ++i) {
    y.push_back(300.0 / (h[i] + 0.2) + 10.0 + (i % 2 ? 1.0 : -1.0));
  }
  const CurveFit f = fit_cascade_curve(h, y);
  EXPECT_LE(f.rms, 1.0 + 1e-9);
  EXPECT_GT(f.rms, 0.9);
  EXPECT_NEAR(f.curve(1.5), 300.0 / 1.7 + 10.0, 1.0);
}

TEST(CascadeCurveFit, RejectsTooFewAltitudes) {
  const std::vector<double> h{1.0, 1.0, 2.0, 2.0}, y{5, 6, 7, 8};
  EXPECT_THROW(fit_cascade_curve(h, y), std::invalid_argument);
  const std::vector<double> bad{1.0, -1.0, 2.0}, y3{1, 2, 3};
  EXPECT_THROW(fit_cascade_curve(bad, y3), std::invalid_argument);
}

TEST(CascadeCalibration, SegmentOnOutline) {
  std::array<Vec2, 12> v{};
  // A square-ish 12-gon is enough: edges along x and y.
  const std::array<Vec2, 12> pts{Vec2(0, 0),   Vec2(100, 0),  Vec2(100, 10), Vec2(60, 10),
                                 Vec2(60, 50), Vec2(100, 50), Vec2(100, 60), Vec2(0, 60),
                                 Vec2(0, 50),  Vec2(40, 50),  Vec2(40, 10),  Vec2(0, 10)};
  v = pts;
  auto seg = [](Vec2 a, Vec2 b) {
    IdealSegment s;
    s.a = a;
    s.b = b;
    s.length = (b - a).norm();
    return s;
  };
  EXPECT_TRUE(segment_on_outline(seg({10, 0.8}, {90, -0.6}), v, 2.5));
  EXPECT_TRUE(segment_on_outline(seg({60.5, 15}, {59.8, 45}), v, 2.5));
  EXPECT_FALSE(segment_on_outline(seg({10, 4}, {90, 4}), v, 2.5));    // off the edge
  EXPECT_FALSE(segment_on_outline(seg({20, -10}, {25, 9}), v, 2.5));  // across it
  EXPECT_FALSE(segment_on_outline(seg({10, 30}, {30, 30}), v, 2.5));  // inside the H
}

struct Fixture {
  CameraFile camera = load_camera_file(kSrc + "/config/cameras/cam-pelican.toml");
  TargetFile target = load_target_file(kSrc + "/config/targets/h1.toml");
};

RenderGrid small_grid(std::uint64_t seed) {
  RenderGrid g;
  g.min_altitude_m = 0.8;
  g.max_altitude_m = 3.0;
  g.steps = 6;
  g.frames_per_step = 5;
  g.seed = seed;
  return g;
}

TEST(CascadeCalibration, CalibratedConstantsPassTheTrueHOnHeldOutRenders) {
  Fixture fx;
  const std::vector<CalibrationFrame> frames =
      render_calibration_frames(fx.camera, fx.target, small_grid(7));
  const CalibrationResult r = calibrate_cascade(frames);
  EXPECT_EQ(r.frames, 30);
  EXPECT_GE(r.usable, 29);
  for (const FrameSample& s : r.samples) {
    if (s.usable) {
      EXPECT_GE(s.h_points, 7);
      EXPECT_GT(s.eps_px, 1.0);
      EXPECT_GT(s.roi_px, 0.0);
    }
  }
  // The measured ROI side follows the H's projected size: about its diagonal × f / h.
  const double diag = std::hypot(0.30, 0.18) * fx.camera.model.intrinsics().fx;
  EXPECT_GT(r.params.roi_px(1.0), 0.8 * diag);
  EXPECT_LT(r.params.roi_px(1.0), 2.0 * diag);
  EXPECT_GT(r.params.roi_px(1.0), r.params.roi_px(3.0));

  // On the calibration frames the real cascade agrees with the measurement.
  const CascadeCheck train = check_cascade(r.params, frames);
  EXPECT_GE(train.passed, r.usable - 1);

  RenderGrid held = held_out_grid(small_grid(7));
  held.steps = 8;
  held.frames_per_step = 5;
  const std::vector<CalibrationFrame> test = render_calibration_frames(fx.camera, fx.target, held);
  const CascadeCheck c = check_cascade(r.params, test);
  const CascadeCheck lin = check_cascade(CascadeParams{}, test);
  std::printf("held-out: calibrated %d/%d (search %d), Lin defaults %d/%d (search %d)\n", c.passed,
              c.frames, c.passed_search, lin.passed, lin.frames, lin.passed_search);
  EXPECT_EQ(c.frames, 40);
  EXPECT_GE(c.pass_rate(), 0.95);
}

TEST(CascadeCalibration, Deterministic) {
  Fixture fx;
  RenderGrid g = small_grid(3);
  g.steps = 3;
  g.frames_per_step = 3;
  const auto f1 = render_calibration_frames(fx.camera, fx.target, g);
  const auto f2 = render_calibration_frames(fx.camera, fx.target, g);
  ASSERT_EQ(f1.size(), f2.size());
  for (std::size_t i = 0; i < f1.size(); ++i) {
    EXPECT_EQ(f1[i].grey, f2[i].grey);
    EXPECT_EQ(f1[i].on_h, f2[i].on_h);
  }
  const std::string a = cascade_params_text(calibrate_cascade(f1).params, "");
  const std::string b = cascade_params_text(calibrate_cascade(f2).params, "");
  EXPECT_EQ(a, b);
  // Another seed gives other frames.
  g.seed = 4;
  const auto f3 = render_calibration_frames(fx.camera, fx.target, g);
  EXPECT_NE(f1[0].grey, f3[0].grey);

  // The text is a cascade file that reads back to the same constants.
  const CascadeParams p = calibrate_cascade(f1).params;
  const std::string path = std::string(DECKHAND_BINARY_DIR) + "/test_cascade_roundtrip.toml";
  {
    std::ofstream os(path);
    os << cascade_params_text(p, "round trip\nsecond line");
  }
  const CascadeParams q = load_cascade_file(path);
  EXPECT_EQ(cascade_params_text(q, ""), a);
  std::remove(path.c_str());
}

TEST(CascadeCalibration, BadInputNamesTheFile) {
  Fixture fx;
  const TargetFile moire = load_target_file(kSrc + "/config/targets/mt1.toml");
  try {
    validate_render_grid(fx.camera, moire, small_grid(1));
    FAIL() << "a moire target was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mt1.toml: not an h-marker target"), std::string::npos)
        << e.what();
  }
  RenderGrid g = small_grid(1);
  g.min_altitude_m = 2.0;
  g.max_altitude_m = 1.0;
  EXPECT_THROW(validate_render_grid(fx.camera, fx.target, g), ConfigError);
  g = small_grid(1);
  g.steps = 2;
  EXPECT_THROW(validate_render_grid(fx.camera, fx.target, g), ConfigError);
  g = small_grid(1);
  g.min_altitude_m = 0.2;  // the H-1 (0.30 m) is wider than cam-pelican's view there
  try {
    validate_render_grid(fx.camera, fx.target, g);
    FAIL() << "an H out of view was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cam-pelican.toml: the H of"), std::string::npos)
        << e.what();
  }
}

TEST(CascadeCalibration, CommittedCascadeFilesLoadThroughTheSettings) {
  // config/cascades/*.cascade.toml are what the command wrote; [hmarker] cascade_file takes
  // them (relative to the config file) and they are not Lin et al.'s defaults.
  for (const char* name :
       {"cam-pelican_h1.cascade.toml", "helipad-yolo-picam_octagon.cascade.toml"}) {
    const std::string text = std::string("[hmarker]\ncascade_file = \"cascades/") + name + "\"\n";
    TomlDocument doc = TomlDocument::parse(text, kSrc + "/config/deckhand-test.toml");
    TableReader root = doc.root();
    TableReader t = root.table("hmarker");
    const HMarkerSettings s = read_hmarker_settings(t);
    const CascadeParams& p = s.detector.cascade;
    EXPECT_NE(cascade_params_text(p, ""), cascade_params_text(CascadeParams{}, "")) << name;
    for (int i = 0; i < p.n_hypotheses; ++i) {
      const double h = p.altitude_hypotheses_m[static_cast<std::size_t>(i)];
      EXPECT_GT(p.eps_px(h), 0) << name;
      EXPECT_GT(p.roi_px(h), 0) << name;
    }
  }
}

}  // namespace
}  // namespace deckhand::hmarker
