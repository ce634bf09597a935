// Nested targets (issue 20), the parts without images: the two target files (their outer marker
// is the reference target, unchanged), what the [inner] table refuses, the deterministic
// rotation, the frame mapping and its covariance, the handover rule and its hysteresis, and the
// NestedEstimator's choices driven by scripted estimators (which one runs, when the other runs
// too, stale histories reset, the half turn, the flag and columns).
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <string>

#include "config/toml_reader.h"
#include "targets/nested_target.h"
#include "vision/nested/nested_estimator.h"
#include "vision/nested/nested_factory.h"
#include "vision/nested/nested_frames.h"
#include "vision/nested/nested_settings.h"

namespace deckhand::nested {
namespace {

std::string src(const std::string& rel) {
  return std::string(DECKHAND_SOURCE_DIR) + "/" + rel;
}

TargetFile parse(const std::string& text) {
  TomlDocument doc = TomlDocument::parse(text, "test.toml");
  TableReader root = doc.root();
  return read_target_file(root);
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(NestedTarget, Mt1NestedIsMt1PlusABlueInnerCell) {
  const TargetFile n = load_target_file(src("config/targets/mt1-nested.toml"));
  const TargetFile r = load_target_file(src("config/targets/mt1.toml"));
  ASSERT_TRUE(n.is_nested());
  EXPECT_FALSE(r.is_nested());
  const auto& a = std::get<MoireTarget>(n.target);
  const auto& b = std::get<MoireTarget>(r.target);
  EXPECT_EQ(a.board_size_m, b.board_size_m);
  EXPECT_EQ(a.gap_m, b.gap_m);
  EXPECT_EQ(a.refractive_index, b.refractive_index);
  EXPECT_EQ(a.light_colour, LightColour::kRed);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(a.lights[i].position_m, b.lights[i].position_m);
    EXPECT_EQ(a.lights[i].radius_m, b.lights[i].radius_m);
  }
  ASSERT_EQ(a.windows.size(), b.windows.size());
  for (std::size_t i = 0; i < a.windows.size(); ++i) {
    EXPECT_EQ(a.windows[i].name, b.windows[i].name);
    EXPECT_EQ(a.windows[i].min_m, b.windows[i].min_m);
    EXPECT_EQ(a.windows[i].max_m, b.windows[i].max_m);
    EXPECT_EQ(a.windows[i].wavelength_m, b.windows[i].wavelength_m);
  }
  const auto& in = std::get<MoireTarget>(n.inner->target);
  EXPECT_EQ(in.light_colour, LightColour::kBlue);
  EXPECT_EQ(in.gap_m, 0.004);
  EXPECT_EQ(in.light('B').position_m, Vec2(0.017, -0.017));
  EXPECT_EQ(in.window("FX")->wavelength_m, 0.0005);
  EXPECT_TRUE(n.inner->target_from_inner.R.isIdentity(0.0));
}

TEST(NestedTarget, H1NestedIsH1PlusADarkInnerHOnTheCrossbar) {
  const TargetFile n = load_target_file(src("config/targets/h1-nested.toml"));
  const auto& a = std::get<HMarkerTarget>(n.target);
  const TargetFile h1 = load_target_file(src("config/targets/h1.toml"));
  const auto& b = std::get<HMarkerTarget>(h1.target);
  EXPECT_EQ(a.vertices(), b.vertices());
  EXPECT_EQ(a.ring_outer_radius_m, b.ring_outer_radius_m);
  EXPECT_EQ(a.ring_width_m, b.ring_width_m);
  EXPECT_EQ(a.polarity, b.polarity);
  ASSERT_TRUE(n.is_nested());
  const auto& h = std::get<HMarkerTarget>(n.inner->target);
  EXPECT_EQ(h.polarity, MarkerPolarity::kDarkOnLight);
  EXPECT_EQ(h.ring_outer_radius_m, 0.0);
  // Turned 90°: exactly, so x_I is +y_T.
  const Mat3& R = n.inner->target_from_inner.R;
  EXPECT_EQ(R(0, 0), 0.0);
  EXPECT_EQ(R(1, 0), 1.0);
  EXPECT_EQ(R(0, 1), -1.0);
  // The inner H's corner (−L, −W) in I lands at (W, −L) in T: on the crossbar.
  const Vec2 c = inner_to_target(*n.inner, Vec2(-0.012, -0.0072));
  EXPECT_DOUBLE_EQ(c.x(), 0.0072);
  EXPECT_DOUBLE_EQ(c.y(), -0.012);
}

const char* kMoireBase = R"(kind = "moire"
name = "t"
board_size_m = 0.26
gap_m = 0.012
refractive_index = 1.49
[lights]
A = { position_m = [0.12, -0.07], radius_m = 0.005 }
B = { position_m = [0.12, -0.12], radius_m = 0.005 }
C = { position_m = [0.12, 0.12], radius_m = 0.005 }
D = { position_m = [-0.12, 0.12], radius_m = 0.005 }
E = { position_m = [-0.12, -0.12], radius_m = 0.005 }
[[windows]]
name = "FX"
wavelength_m = 0.001
axis = "x"
x_range_m = [-0.10, 0.10]
y_range_m = [-0.10, -0.07]
start_m = -0.10
[[windows]]
name = "CX"
wavelength_m = 0.002
axis = "x"
x_range_m = [-0.10, 0.10]
y_range_m = [0.07, 0.10]
start_m = -0.10
[[windows]]
name = "FY"
wavelength_m = 0.001
axis = "y"
x_range_m = [0.07, 0.10]
y_range_m = [-0.065, 0.065]
start_m = -0.065
[[windows]]
name = "CY"
wavelength_m = 0.002
axis = "y"
x_range_m = [-0.10, -0.07]
y_range_m = [-0.065, 0.065]
start_m = -0.065
)";

std::string moire_inner(double board, const std::string& colour) {
  return std::string(kMoireBase) +
         "[inner]\nname = \"i\"\noffset_m = [0.0, 0.0]\nboard_size_m = " + std::to_string(board) +
         "\ngap_m = 0.004\nrefractive_index = 1.49\nlight_colour = \"" + colour +
         "\"\n"
         "[inner.lights]\n"
         "A = { position_m = [0.017, -0.0099], radius_m = 0.0015 }\n"
         "B = { position_m = [0.017, -0.017], radius_m = 0.0015 }\n"
         "C = { position_m = [0.017, 0.017], radius_m = 0.0015 }\n"
         "D = { position_m = [-0.017, 0.017], radius_m = 0.0015 }\n"
         "E = { position_m = [-0.017, -0.017], radius_m = 0.0015 }\n"
         "[[inner.windows]]\nname = \"FX\"\nwavelength_m = 0.0005\naxis = \"x\"\n"
         "x_range_m = [-0.05, 0.03]\ny_range_m = [-0.05, -0.03]\nstart_m = -0.05\n"
         "[[inner.windows]]\nname = \"CX\"\nwavelength_m = 0.001\naxis = \"x\"\n"
         "x_range_m = [-0.03, 0.05]\ny_range_m = [0.03, 0.05]\nstart_m = -0.03\n"
         "[[inner.windows]]\nname = \"FY\"\nwavelength_m = 0.0005\naxis = \"y\"\n"
         "x_range_m = [0.03, 0.05]\ny_range_m = [-0.05, 0.03]\nstart_m = -0.05\n"
         "[[inner.windows]]\nname = \"CY\"\nwavelength_m = 0.001\naxis = \"y\"\n"
         "x_range_m = [-0.05, -0.03]\ny_range_m = [-0.03, 0.05]\nstart_m = -0.03\n";
}

TEST(NestedTarget, InnerTableRefusesWhatWouldMixTheMarkers) {
  EXPECT_EQ(error_of(moire_inner(0.11, "blue")), "");
  // The cell's square reaches into MT-1's windows (|x| = 0.07).
  const std::string big = error_of(moire_inner(0.15, "blue"));
  EXPECT_NE(big.find("test.toml"), std::string::npos) << big;
  EXPECT_NE(big.find("inner.board_size_m"), std::string::npos) << big;
  EXPECT_NE(big.find("overlaps the outer window"), std::string::npos) << big;
  // Same colour: the detectors would take each other's lights.
  const std::string red = error_of(moire_inner(0.11, "red"));
  EXPECT_NE(red.find("inner.light_colour"), std::string::npos) << red;
  // A light off the cell's square.
  const std::string off = error_of(moire_inner(0.03, "blue"));
  EXPECT_NE(off.find("outside the inner board"), std::string::npos) << off;
  // offset_m is required; unknown keys are errors.
  std::string no_offset = moire_inner(0.11, "blue");
  no_offset.replace(no_offset.find("offset_m = [0.0, 0.0]\n"), 22, "");
  EXPECT_NE(error_of(no_offset).find("inner.offset_m"), std::string::npos) << error_of(no_offset);
  EXPECT_NE(error_of(moire_inner(0.11, "blue") + "bogus = 1\n").find("bogus"), std::string::npos);

  const std::string h = R"(kind = "h-marker"
name = "h"
length_m = 0.30
width_m = 0.18
stroke_m = 0.04
crossbar_height_m = 0.04
ring_outer_radius_m = 0.30
ring_width_m = 0.04
[inner]
name = "i"
offset_m = [0.0, 0.0]
yaw_deg = 90.0
width_m = 0.0144
stroke_m = 0.0032
crossbar_height_m = 0.0032
)";
  EXPECT_EQ(error_of(h + "length_m = 0.024\npolarity = \"dark-on-light\"\n"), "");
  EXPECT_NE(error_of(h + "length_m = 0.024\n").find("inner.polarity"), std::string::npos);
  // Turned 90°, the inner H's length runs along y_T: 0.2 m reaches past the uprights (0.09).
  EXPECT_NE(error_of(h + "length_m = 0.2\npolarity = \"dark-on-light\"\n")
                .find("does not lie on the outer H's paint"),
            std::string::npos);
  EXPECT_NE(error_of(h + "length_m = 0.024\npolarity = \"dark-on-light\"\n"
                         "ring_outer_radius_m = 0.02\nring_width_m = 0.002\n")
                .find("no ring"),
            std::string::npos);
}

TEST(NestedTarget, DeterministicRotationIsExactAtRightAnglesAndAccurateBetween) {
  for (double d : {0.0, 90.0, 180.0, 270.0, -90.0, 360.0, -180.0}) {
    const Vec2 cs = det_cos_sin_deg(d);
    EXPECT_EQ(cs.x() * cs.x() + cs.y() * cs.y(), 1.0) << d;
    EXPECT_TRUE(cs.x() == 0.0 || std::fabs(cs.x()) == 1.0) << d;
  }
  EXPECT_EQ(det_cos_sin_deg(90.0), Vec2(0.0, 1.0));
  EXPECT_EQ(det_cos_sin_deg(-90.0), Vec2(0.0, -1.0));
  for (double d = -359.0; d < 360.0; d += 7.3) {
    const Vec2 cs = det_cos_sin_deg(d);
    EXPECT_NEAR(cs.x(), std::cos(deg_to_rad(d)), 1e-15) << d;
    EXPECT_NEAR(cs.y(), std::sin(deg_to_rad(d)), 1e-15) << d;
  }
}

TEST(NestedFrames, InnerPoseAndCovarianceCarriedToT) {
  const Pose T_I = inner_frame_pose(Vec2(0.01, -0.02), 90.0);
  Pose p{rotation_from_euler({0.02, -0.03, 0.4}), Vec3(0.1, 0.02, -0.3)};
  Mat6 c = Mat6::Zero();
  c.diagonal() << 1e-6, 4e-6, 9e-6, 1e-4, 2e-4, 3e-4;
  c(0, 5) = c(5, 0) = 1e-5;
  Pose q = p;
  Mat6 cq = c;
  map_to_target(T_I, q, cq);
  EXPECT_TRUE(q.p.isApprox(Vec3(0.01 - 0.02, -0.02 + 0.1, -0.3), 1e-15));
  const EulerZyx e = euler_from_rotation(q.R);
  EXPECT_NEAR(e.roll_rad, 0.02, 1e-12);
  EXPECT_NEAR(e.pitch_rad, -0.03, 1e-12);
  EXPECT_NEAR(e.yaw_rad, 0.4 + kPi / 2, 1e-12);
  // A quarter turn swaps the x and y variances; x's covariance with yaw moves to y.
  EXPECT_DOUBLE_EQ(cq(0, 0), 4e-6);
  EXPECT_DOUBLE_EQ(cq(1, 1), 1e-6);
  EXPECT_DOUBLE_EQ(cq(2, 2), 9e-6);
  EXPECT_DOUBLE_EQ(cq(1, 5), 1e-5);
  EXPECT_DOUBLE_EQ(cq(0, 5), 0.0);
  EXPECT_DOUBLE_EQ(cq(5, 5), 3e-4);
  // The half turn: its twin, the same variances, the sign of position–angle terms flipped.
  Pose t = p;
  Mat6 ct = c;
  half_turn(t, ct);
  EXPECT_TRUE(t.p.isApprox(Vec3(-0.1, -0.02, -0.3)));
  EXPECT_NEAR(wrap_pi(euler_from_rotation(t.R).yaw_rad - 0.4 - kPi), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(ct(0, 0), c(0, 0));
  EXPECT_DOUBLE_EQ(ct(0, 5), -1e-5);
  EXPECT_LT(heading_agreement(t.R, p.R), 0);
  EXPECT_GT(heading_agreement(q.R, q.R), 0);
}

// ---- the handover rule --------------------------------------------------------------------

struct HandoverRig {
  CameraFile cam = load_camera_file(src("config/cameras/cam-moire.toml"));
  TargetFile tf = load_target_file(src("config/targets/mt1-nested.toml"));
  std::vector<Vec3> outer, inner;
  HandoverRig() {
    for (const auto& l : std::get<MoireTarget>(tf.target).lights) {
      outer.emplace_back(l.position_m.x(), l.position_m.y(), 0.0);
    }
    for (const auto& l : std::get<MoireTarget>(tf.inner->target).lights) {
      inner.emplace_back(l.position_m.x(), l.position_m.y(), 0.0);
    }
  }
  Handover make(HandoverSettings s = {}) const {
    return Handover(cam.model, CameraMount::spec_default(), outer, inner, s);
  }
};

Pose level_at(double h, double yaw_deg = 0, double x = 0) {
  return {rotation_from_euler({0, 0, deg_to_rad(yaw_deg)}), Vec3(x, 0, -h)};
}

TEST(NestedHandover, MarginsFollowTheGeometry) {
  HandoverRig r;
  const Handover h = r.make();
  // MT-1's lights span 0.24 m: level at yaw 0 the outer B/C row is 0.12·600/h px from the
  // centre row (k1 < 0 pulls it in a little): inside at 0.35 m, outside at 0.25 m.
  const Visibility hi = h.visibility(level_at(0.35));
  const Visibility lo = h.visibility(level_at(0.25));
  EXPECT_GT(hi.outer_margin_px, 10);
  EXPECT_LT(lo.outer_margin_px, 0);
  // The inner square's side (34 mm) at 0.3 m: about 68 px; at 0.08 m about 250 px.
  EXPECT_NEAR(h.visibility(level_at(0.3)).inner_size_px, 68, 3);
  EXPECT_NEAR(h.visibility(level_at(0.08)).inner_size_px, 250, 6);
  EXPECT_GT(h.visibility(level_at(0.08)).inner_margin_px, 100);
  // At 45° of yaw the corners leave first: the margin is smaller at the same height.
  EXPECT_LT(h.visibility(level_at(0.35, 45)).outer_margin_px, hi.outer_margin_px - 40);
  // Behind the camera: no margin at all.
  EXPECT_LE(h.visibility(level_at(-0.5)).outer_margin_px, -1e6);
  EXPECT_EQ(h.visibility(level_at(-0.5)).inner_size_px, 0);
}

TEST(NestedHandover, HysteresisBand) {
  HandoverRig r;
  const Handover h = r.make({8, 40, 30});
  Visibility v;
  v.inner_size_px = 100;
  v.outer_margin_px = 20;  // inside the band: the current choice stays
  EXPECT_EQ(h.preferred(v, Source::kOuter), Source::kOuter);
  EXPECT_EQ(h.preferred(v, Source::kInner), Source::kInner);
  v.outer_margin_px = 7.9;
  EXPECT_EQ(h.preferred(v, Source::kOuter), Source::kInner);
  v.outer_margin_px = 40;
  EXPECT_EQ(h.preferred(v, Source::kInner), Source::kOuter);
  // An inner marker too small to be read is never preferred.
  v.outer_margin_px = -100;
  v.inner_size_px = 29;
  EXPECT_EQ(h.preferred(v, Source::kOuter), Source::kOuter);
  EXPECT_EQ(h.preferred(v, Source::kInner), Source::kInner);  // not 15 % below: still the inner
  v.inner_size_px = 25;
  EXPECT_EQ(h.preferred(v, Source::kInner), Source::kOuter);
  EXPECT_THROW(r.make({40, 8, 30}), std::invalid_argument);
}

TEST(NestedSettings, TableKeysRangesAndErrors) {
  TomlDocument doc = TomlDocument::parse(
      "[nested]\nleave_margin_px = -20\nreturn_margin_px = 5\ninner_min_size_px = 50\n"
      "history_max_gap_s = 0.2\n",
      "d.toml");
  TableReader t = doc.root().table("nested");
  const NestedConfig c = read_nested_settings(t);
  EXPECT_EQ(*c.leave_margin_px, -20);
  EXPECT_EQ(*c.return_margin_px, 5);
  EXPECT_EQ(c.history_max_gap_s, 0.2);
  const TargetFile tf = load_target_file(src("config/targets/h1-nested.toml"));
  const NestedSettings s = nested_settings_for(tf, c);
  EXPECT_EQ(s.handover.inner_min_size_px, 50);
  // Left out: the family's defaults.
  const NestedSettings d = nested_settings_for(tf, NestedConfig{});
  EXPECT_LT(d.handover.leave_margin_px, d.handover.return_margin_px);
  auto err = [](const std::string& text) {
    try {
      TomlDocument d2 = TomlDocument::parse(text, "d.toml");
      TableReader t2 = d2.root().table("nested");
      read_nested_settings(t2);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(err("[nested]\nleave_margin_px = 10\nreturn_margin_px = 5\n").find("return_margin_px"),
            std::string::npos);
  EXPECT_NE(err("[nested]\nbogus = 1\n").find("bogus"), std::string::npos);
  EXPECT_NE(err("[nested]\ninner_min_altitude_m = 2\ninner_max_altitude_m = 1\n")
                .find("inner_max_altitude_m"),
            std::string::npos);
}

TEST(NestedSettings, InnerHSettingsScaleTheCascadeAndDropTheRing) {
  const TargetFile tf = load_target_file(src("config/targets/h1-nested.toml"));
  const auto& outer = std::get<HMarkerTarget>(tf.target);
  hmarker::HMarkerSettings o;
  o.deck_yaw_rad = 0.1;
  const hmarker::HMarkerSettings s = inner_h_settings(o, outer, *tf.inner, NestedConfig{});
  EXPECT_NEAR(*s.deck_yaw_rad, 0.1 + kPi / 2, 1e-12);
  EXPECT_FALSE(s.ring_cue);
  EXPECT_EQ(s.detector.min_altitude_m, 0.04);
  const double k = 0.024 / 0.30;
  // The inner H at k·h looks like the outer at h: the curves agree there.
  for (double h : {1.0, 1.7, 2.6}) {
    EXPECT_NEAR(s.detector.cascade.eps_px(k * h), o.detector.cascade.eps_px(h), 1e-9);
    EXPECT_NEAR(s.detector.cascade.roi_px(k * h), o.detector.cascade.roi_px(h), 1e-9);
  }
  EXPECT_NEAR(s.detector.cascade.altitude_hypotheses_m[0],
              k * o.detector.cascade.altitude_hypotheses_m[0], 1e-12);
}

// ---- the estimator's choices, driven by scripted estimators ---------------------------------

// A PoseEstimator that returns what a script says, and records that it ran (a test double
// for the two markers' estimators; the real ones run on renders in test_nested_render).
class Scripted final : public PoseEstimator {
 public:
  struct Step {
    bool ok = false;
    Pose pose;
    std::uint32_t flags = 0;
  };
  std::deque<Step> script;
  int runs = 0, resets = 0;
  std::string label;
  explicit Scripted(std::string l) : label(std::move(l)) {}
  VisionMeasurement process(const ImageView&, std::uint64_t frame, std::int64_t t) override {
    ++runs;
    VisionMeasurement m;
    m.frame = frame;
    m.t_capture_ns = t;
    m.extra.fill(std::nan(""));
    Step s = script.empty() ? Step{} : script.front();
    if (!script.empty()) {
      script.pop_front();
    }
    if (s.ok) {
      m.status = VisionStatus::kOk;
      m.target_from_body = s.pose;
      m.flags = s.flags;
      m.covariance = Mat6::Identity() * 1e-6;
      m.extra[0] = label == "inner" ? 11 : 10;
      m.stage_ns[0] = label == "inner" ? 200 : 100;
    }
    return m;
  }
  void reset() override { ++resets; }
  std::span<const std::string_view> extra_column_names() const override { return kCols; }
  std::span<const std::string_view> stage_names() const override { return kStages; }
  std::string_view name() const override { return "scripted"; }
  static constexpr std::array<std::string_view, 1> kCols{"c"};
  static constexpr std::array<std::string_view, 1> kStages{"s"};
};

struct EstRig {
  HandoverRig h;
  Scripted* outer = nullptr;
  Scripted* inner = nullptr;
  std::unique_ptr<NestedEstimator> est;
  explicit EstRig(bool half_turn = false, const Pose& T_I = Pose{}) {
    MarkerSpec o, i;
    auto a = std::make_unique<Scripted>("outer");
    auto b = std::make_unique<Scripted>("inner");
    outer = a.get();
    inner = b.get();
    o.estimator = std::move(a);
    i.estimator = std::move(b);
    o.key_points_T = h.outer;
    i.key_points_T = h.inner;
    i.target_from_marker = T_I;
    o.half_turn_symmetric = i.half_turn_symmetric = half_turn;
    NestedSettings s;
    s.handover = {8, 40, 30};
    est = std::make_unique<NestedEstimator>(h.cam.model, CameraMount::spec_default(), std::move(o),
                                            std::move(i), s);
  }
  std::uint8_t px[4] = {};
  VisionMeasurement step(std::int64_t t_ms) {
    ImageView v;
    v.data = px;
    v.width = 1;
    v.height = 1;
    v.stride_bytes = 1;
    v.format = PixelFormat::kGrey;
    return est->process(v, static_cast<std::uint64_t>(t_ms), t_ms * 1'000'000);
  }
};

TEST(NestedEstimatorLogic, OuterFirstThenTheFrameDecides) {
  EstRig r;
  const std::size_t mc = r.est->marker_column();
  EXPECT_EQ(r.est->extra_column_names()[0], "c");
  EXPECT_EQ(r.est->extra_column_names()[mc], "marker");
  // No history: the outer runs first; at 0.5 m it is well in view, so only it runs.
  r.outer->script.push_back({true, level_at(0.5), 0});
  VisionMeasurement m = r.step(0);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m.extra[mc], 0);
  EXPECT_EQ(m.extra[mc + 1], 1);
  EXPECT_EQ(r.inner->runs, 0);
  EXPECT_EQ(m.flags & kFlagInnerMarker, 0u);
  // The outer measures 0.26 m: its lights leave the view, so the inner runs too and is used.
  r.outer->script.push_back({true, level_at(0.26), 0});
  r.inner->script.push_back({true, level_at(0.26), 0});
  m = r.step(33);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m.extra[mc], 1);
  EXPECT_EQ(m.extra[mc + 1], 2);
  EXPECT_NE(m.flags & kFlagInnerMarker, 0u);
  EXPECT_EQ(m.extra[0], 11);                 // the inner's own columns
  EXPECT_EQ(m.stage_ns[0], 300);             // both runs' time
  EXPECT_NEAR(m.extra[mc + 2], 0.0, 1e-12);  // the two poses' distance
  // Predicted inner now: only the inner runs while it is used.
  r.inner->script.push_back({true, level_at(0.25), 0});
  m = r.step(66);
  EXPECT_EQ(m.extra[mc], 1);
  EXPECT_EQ(r.outer->runs, 2);
  // The inner finds nothing: the outer is tried on the same frame.
  r.outer->script.push_back({true, level_at(0.5), 0});
  m = r.step(99);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m.extra[mc], 0);
  EXPECT_EQ(r.est->stats().switches, 2u);
  // Neither: lost, both ran.
  m = r.step(132);
  EXPECT_FALSE(m.ok());
  EXPECT_EQ(m.extra[mc + 1], 2);
  EXPECT_TRUE(std::isnan(m.extra[mc]));
}

TEST(NestedEstimatorLogic, HysteresisKeepsTheInnerInTheBand) {
  EstRig r;
  const std::size_t mc = r.est->marker_column();
  r.outer->script.push_back({true, level_at(0.26), 0});
  r.inner->script.push_back({true, level_at(0.26), 0});
  ASSERT_EQ(r.step(0).extra[mc], 1);
  // Climbing: at 0.33 m the outer margin is inside the band (8 … 40 px): the inner stays and
  // the outer is not run.
  r.inner->script.push_back({true, level_at(0.33), 0});
  const Visibility v = r.est->handover().visibility(level_at(0.33));
  ASSERT_GT(v.outer_margin_px, 8);
  ASSERT_LT(v.outer_margin_px, 40);
  EXPECT_EQ(r.step(33).extra[mc], 1);
  EXPECT_EQ(r.outer->runs, 1);
  // At 0.45 m the outer is back well inside: the inner's own pose says so, the outer runs.
  r.inner->script.push_back({true, level_at(0.45), 0});
  r.outer->script.push_back({true, level_at(0.45), 0});
  EXPECT_EQ(r.step(66).extra[mc], 0);
}

TEST(NestedEstimatorLogic, StaleHistoryIsResetAndTheFrameWins) {
  EstRig r;
  r.outer->script.push_back({true, level_at(0.5), 0});
  r.step(0);
  EXPECT_EQ(r.outer->resets, 0);
  // 2 s later (or earlier: frames out of order) the outer's history is stale: reset first, and
  // the prediction is too old to choose — the outer runs first again.
  r.outer->script.push_back({true, level_at(0.5), 0});
  r.step(2000);
  EXPECT_EQ(r.outer->resets, 1);
  r.outer->script.push_back({true, level_at(0.5), 0});
  r.step(100);
  EXPECT_EQ(r.outer->resets, 2);
  EXPECT_EQ(r.est->stats().resets, 2u);
  // A wrong prediction (the last frame said inner) on a frame whose own pose is high: the
  // inner runs first and fails, or succeeds at 0.6 m — either way the outer's pose is used.
  r.outer->script.push_back({true, level_at(0.26), 0});
  r.inner->script.push_back({true, level_at(0.26), 0});
  ASSERT_EQ(r.step(133).extra[r.est->marker_column()], 1);
  r.inner->script.push_back({true, level_at(0.6), 0});
  r.outer->script.push_back({true, level_at(0.6), 0});
  EXPECT_EQ(r.step(166).extra[r.est->marker_column()], 0);
}

TEST(NestedEstimatorLogic, InnerFrameMappingAndTheHalfTurn) {
  const Pose T_I = inner_frame_pose(Vec2::Zero(), 90.0);
  EstRig r(true, T_I);
  // An outer fix at yaw 10°, then the inner (in its own frame, turned 90°) at yaw −80° + 180°:
  // in T that is 10° + 180°, the twin — turned back by the nested chain.
  r.outer->script.push_back({true, level_at(0.26, 10), kFlagYawAmbiguous});
  r.inner->script.push_back(
      {true, level_at(0.26, -80 + 180), kFlagYawAmbiguous | kFlagYawFromContinuity});
  const VisionMeasurement m = r.step(0);
  ASSERT_TRUE(m.ok());
  ASSERT_EQ(m.extra[r.est->marker_column()], 1);
  EXPECT_NEAR(rad_to_deg(euler_from_rotation(m.target_from_body.R).yaw_rad), 10.0, 1e-9);
  EXPECT_EQ(r.est->stats().half_turns, 1u);
  EXPECT_NE(m.flags & kFlagYawFromContinuity, 0u);
  EXPECT_NE(m.flags & kFlagYawAmbiguous, 0u);  // the chain was never anchored
  // An anchored yaw (IMU) is kept as measured, whatever the chain says.
  r.inner->script.push_back({true, level_at(0.26, 100), kFlagYawFromImu});
  const VisionMeasurement a = r.step(33);
  EXPECT_NEAR(std::fabs(rad_to_deg(euler_from_rotation(a.target_from_body.R).yaw_rad)), 170.0,
              1e-9);
  // ... and once anchored, the chain clears the ambiguity of the twin it resolves.
  r.inner->script.push_back({true, level_at(0.26, 100 + 180), kFlagYawAmbiguous});
  const VisionMeasurement b = r.step(66);
  EXPECT_NEAR(std::fabs(rad_to_deg(euler_from_rotation(b.target_from_body.R).yaw_rad)), 170.0,
              1e-9);
  EXPECT_EQ(b.flags & kFlagYawAmbiguous, 0u);
}

TEST(NestedEstimatorLogic, RefusesEstimatorsOfTwoFamilies) {
  class Other final : public PoseEstimator {
   public:
    VisionMeasurement process(const ImageView&, std::uint64_t, std::int64_t) override { return {}; }
    void reset() override {}
    std::span<const std::string_view> extra_column_names() const override { return {}; }
    std::span<const std::string_view> stage_names() const override { return {}; }
    std::string_view name() const override { return "other"; }
  };
  HandoverRig h;
  MarkerSpec o, i;
  o.estimator = std::make_unique<Scripted>("outer");
  i.estimator = std::make_unique<Other>();
  o.key_points_T = h.outer;
  i.key_points_T = h.inner;
  EXPECT_THROW(NestedEstimator(h.cam.model, CameraMount::spec_default(), std::move(o), std::move(i),
                               NestedSettings{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace deckhand::nested
