// The MT-1 physics, measured on rendered images (issue 3): fringe period near the principal
// point, the chirp that exact refraction adds across a window, the fringe phase after a move of
// one moiré period, and the red lights' centroids. These also guard the estimators' model.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <optional>

#include "physics_support.h"

namespace deckhand::render {
namespace {

using test::fit_triangle;
using test::level_pose;
using test::Plane;
using test::ViewGeometry;

using test::aimed_pose;

struct MoireBench {
  CameraFile cam = test::measuring_camera("cam-moire", PixelFormat::kRgb24);
  TargetFile tgt = test::reference_target("mt1");
  const MoireTarget& mt1() const { return std::get<MoireTarget>(tgt.target); }
  Renderer renderer{cam, tgt};

  // Luminance (mean of R, G, B) in DN of a noise-free frame, and the render's truth.
  Plane render(const Pose& pose, RenderStats* st = nullptr, bool noise = false) {
    RenderRequest req;
    req.target_from_body = pose;
    req.noise = noise;
    const auto f = renderer.render(req, st);
    const int W = cam.model.width(), H = cam.model.height();
    Plane p = test::plane_of(f, W, H, PixelFormat::kRgb24, 0);
    const Plane g = test::plane_of(f, W, H, PixelFormat::kRgb24, 1);
    const Plane b = test::plane_of(f, W, H, PixelFormat::kRgb24, 2);
    for (std::size_t i = 0; i < p.v.size(); ++i) {
      p.v[i] = (p.v[i] + g.v[i] + b.v[i]) / 3.0;
    }
    return p;
  }
};

// The window's centre line as seen by a level camera above its centre: for the pixels of the
// central columns whose board point lies inside the window (margin 3 mm), the undistorted image
// coordinate along the fringe direction, the luminance and the board point.
struct Profile {
  std::vector<double> t_px;  // undistorted image coordinate along the measuring axis [px]
  std::vector<double> dn;
  std::vector<Vec2> board;
};

Profile window_profile(const Plane& img, const ViewGeometry& g, const MoireWindow& w,
                       double half_span_px) {
  Profile p;
  const Intrinsics& k = g.camera.intrinsics();
  const int cu = static_cast<int>(std::lround(k.cx)), cv = static_cast<int>(std::lround(k.cy));
  for (int v = cv - static_cast<int>(half_span_px); v <= cv + static_cast<int>(half_span_px); ++v) {
    if (v < 0 || v >= img.height) {
      continue;
    }
    const auto b = g.board_point(Vec2(cu, v));
    if (!b || b->x() < w.min_m.x() + 0.003 || b->x() > w.max_m.x() - 0.003 ||
        b->y() < w.min_m.y() + 0.003 || b->y() > w.max_m.y() - 0.003) {
      continue;
    }
    double sum = 0;
    for (int u = cu - 4; u <= cu + 4; ++u) {
      sum += img.at(u, v);
    }
    const auto xn = g.camera.undistort_pixel(Vec2(cu, v));
    p.t_px.push_back(xn->y() * k.fy);
    p.dn.push_back(sum / 9.0);
    p.board.push_back(*b);
  }
  return p;
}

double small_angle_period_px(const CameraModel& cam, const MoireTarget& m, const MoireWindow& w) {
  return cam.intrinsics().fy * w.wavelength_m * m.refractive_index / m.gap_m;
}

TEST(MoirePhysics, PeriodNearThePrincipalPointIsFLambdaNOverD) {
  MoireBench bench;
  struct Case {
    const char* window;
    double altitude_m;
  };
  for (const Case c : {Case{"FX", 0.30}, Case{"FX", 0.45}, Case{"FX", 0.60}, Case{"FX", 0.90},
                       Case{"CX", 0.30}, Case{"CX", 0.45}}) {
    const MoireWindow& w = *bench.mt1().window(c.window);
    const Vec2 centre = 0.5 * (w.min_m + w.max_m);
    const Pose pose = level_pose(centre.x(), centre.y(), c.altitude_m);
    const Plane img = bench.render(pose);
    const ViewGeometry g(bench.cam.model, pose);
    const double p0 = small_angle_period_px(bench.cam.model, bench.mt1(), w);
    // ±0.8 of a period around the principal point: rays within ~8° of the axis.
    const Profile prof = window_profile(img, g, w, 0.8 * p0);
    ASSERT_GT(prof.t_px.size(), 60u) << c.window << " " << c.altitude_m;
    const auto fit = fit_triangle(prof.t_px, prof.dn, 0.8 * p0, 1.2 * p0);
    EXPECT_NEAR(fit.period / p0, 1.0, 0.02) << c.window << " at " << c.altitude_m << " m";
    EXPECT_GT(fit.amplitude, 150.0) << "fringe contrast";
  }
}

// Dark fringe centres (both rulings' bars interleaved: no light) along a profile: local minima,
// refined by fitting a + b·|t − t0| (the triangle wave's V) within ±half_width px.
std::vector<double> dark_fringes(const Profile& p, double period_px, double half_width) {
  std::vector<double> out;
  const std::size_t n = p.t_px.size();
  const double lo = *std::min_element(p.dn.begin(), p.dn.end());
  const double hi = *std::max_element(p.dn.begin(), p.dn.end());
  for (std::size_t i = 0; i < n; ++i) {
    if (p.dn[i] > lo + 0.25 * (hi - lo)) {
      continue;
    }
    bool is_min = true;
    for (std::size_t j = 0; j < n && is_min; ++j) {
      if (std::fabs(p.t_px[j] - p.t_px[i]) < 0.3 * period_px &&
          (p.dn[j] < p.dn[i] || (p.dn[j] == p.dn[i] && j < i))) {
        is_min = false;
      }
    }
    if (!is_min) {
      continue;
    }
    double best = 1e300, best_t0 = p.t_px[i];
    for (double t0 = p.t_px[i] - 3; t0 <= p.t_px[i] + 3; t0 += 0.005) {
      std::vector<double> g, y;
      for (std::size_t j = 0; j < n; ++j) {
        if (std::fabs(p.t_px[j] - p.t_px[i]) <= half_width) {
          g.push_back(std::fabs(p.t_px[j] - t0));
          y.push_back(p.dn[j]);
        }
      }
      const double r = test::fit_affine(g, y, nullptr, nullptr);
      if (r < best) {
        best = r;
        best_t0 = t0;
      }
    }
    out.push_back(best_t0);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Where a sampled phase φ(t) crosses `level` (linear interpolation between samples).
std::optional<double> crossing(const std::vector<double>& t, const std::vector<double>& phi,
                               double level) {
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    if ((phi[i] - level) * (phi[i + 1] - level) <= 0 && phi[i] != phi[i + 1]) {
      return t[i] + (level - phi[i]) * (t[i + 1] - t[i]) / (phi[i + 1] - phi[i]);
    }
  }
  return std::nullopt;
}

TEST(MoirePhysics, ChirpAcrossTheWindowFollowsExactRefraction) {
  // Level at 0.30 m over the FX window's centre: the rays reach the window's ends at ~18°, where
  // exact Snell stretches the fringes by ~9 % over the small-angle model.
  MoireBench bench;
  const MoireTarget& m = bench.mt1();
  const MoireWindow& w = *m.window("FX");
  const Vec2 centre = 0.5 * (w.min_m + w.max_m);
  const double h = 0.30;
  const Pose pose = level_pose(centre.x(), centre.y(), h);
  const Plane img = bench.render(pose);
  const ViewGeometry g(bench.cam.model, pose);
  const double p0 = small_angle_period_px(bench.cam.model, m, w);
  const Profile prof = window_profile(img, g, w, 400);
  ASSERT_GT(prof.t_px.size(), 300u);

  // Predicted phase along the profile: exact Snell (vector form) and shift = d·X/(n·h).
  std::vector<double> phi_exact, phi_small;
  for (const Vec2& b : prof.board) {
    const Vec3 incident = (Vec3(b.x(), b.y(), 0) - g.T_TC.p).normalized();
    const Vec2 shift = test::snell_shift(incident, m.refractive_index, m.gap_m);
    phi_exact.push_back((shift.x() - w.misalignment_m) / w.wavelength_m);
    phi_small.push_back(m.gap_m * (b.x() - g.T_TC.p.x()) / (m.refractive_index * h) /
                        w.wavelength_m);
  }
  // The whole profile against each model's fringe (free offset and gain only).
  std::vector<double> f_exact, f_small;
  for (std::size_t i = 0; i < phi_exact.size(); ++i) {
    f_exact.push_back(test::fringe(phi_exact[i]));
    f_small.push_back(test::fringe(phi_small[i]));
  }
  const double rms_exact = test::fit_affine(f_exact, prof.dn, nullptr, nullptr);
  const double rms_small = test::fit_affine(f_small, prof.dn, nullptr, nullptr);
  EXPECT_LT(rms_exact, 6.0) << "DN";
  EXPECT_GT(rms_small, 4.0 * rms_exact);

  // Dark fringes, measured on the image, at the exact model's φ = k + 1/2.
  const std::vector<double> dark = dark_fringes(prof, p0, 6.0);
  ASSERT_GE(dark.size(), 4u);
  double worst_exact = 0, worst_small = 0;
  std::vector<double> phase_of_dark;
  for (double t : dark) {
    // The nearest half-integer of the exact phase at this position names the fringe.
    std::size_t i = 0;
    while (i + 1 < prof.t_px.size() && prof.t_px[i + 1] < t) {
      ++i;
    }
    const double level = std::floor(phi_exact[i]) + 0.5;
    phase_of_dark.push_back(level);
    worst_exact = std::max(worst_exact, std::fabs(*crossing(prof.t_px, phi_exact, level) - t));
    if (const auto ts = crossing(prof.t_px, phi_small, level)) {
      worst_small = std::max(worst_small, std::fabs(*ts - t));
    }
  }
  EXPECT_LT(worst_exact, 0.3) << "px";
  EXPECT_GT(worst_small, 2.0) << "px";

  // Mean period over the window: fit φ(t) = c0 + c1·t + c3·t³ to the measured dark fringes and
  // divide the window's length by its phase span (issue 3: ~3–4 % above f·λ·n/d at 0.30 m).
  Eigen::MatrixXd A(dark.size(), 3);
  Eigen::VectorXd b(dark.size());
  for (std::size_t k = 0; k < dark.size(); ++k) {
    A(k, 0) = 1;
    A(k, 1) = dark[k];
    A(k, 2) = dark[k] * dark[k] * dark[k];
    b(k) = phase_of_dark[k];
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  const auto phase = [&](double t) { return c(0) + c(1) * t + c(2) * t * t * t; };
  const auto end_t = [&](double x) {
    const auto px = g.pixel_of(Vec3(x, centre.y(), 0));
    return g.camera.undistort_pixel(*px)->y() * g.camera.intrinsics().fy;
  };
  const double t0 = end_t(w.min_m.x()), t1 = end_t(w.max_m.x());
  const double mean_period = std::fabs((t1 - t0) / (phase(t1) - phase(t0)));
  // The exact model's own mean period over the same span.
  const auto exact_phase = [&](double x) {
    const Vec3 incident = (Vec3(x, centre.y(), 0) - g.T_TC.p).normalized();
    return test::snell_shift(incident, m.refractive_index, m.gap_m).x() / w.wavelength_m;
  };
  const double exact_period =
      std::fabs((t1 - t0) / (exact_phase(w.max_m.x()) - exact_phase(w.min_m.x())));
  RecordProperty("window_mean_period_ratio", std::to_string(mean_period / p0));
  EXPECT_GT(mean_period / p0, 1.025);
  EXPECT_LT(mean_period / p0, 1.045);
  EXPECT_NEAR(mean_period / exact_period, 1.0, 0.003);
}

// Fringe phase (in periods) of a profile sampled along the window at board positions x, for a
// sinusoid of the given period in target coordinates.
double fringe_phase(const std::vector<double>& x, const std::vector<double>& v, double period) {
  double c = 0, s = 0;
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  for (std::size_t i = 0; i < x.size(); ++i) {
    c += (v[i] - mean) * std::cos(2 * M_PI * x[i] / period);
    s += (v[i] - mean) * std::sin(2 * M_PI * x[i] / period);
  }
  return std::atan2(s, c) / (2 * M_PI);
}

TEST(MoirePhysics, MovingOneMoirePeriodReturnsTheFringePhase) {
  MoireBench bench;
  const MoireTarget& m = bench.mt1();
  const MoireWindow& w = *m.window("FX");
  const double h = 0.45, y = 0.5 * (w.min_m.y() + w.max_m.y());
  const double period_m = h * w.wavelength_m * m.refractive_index / m.gap_m;  // h·λ·n/d
  const double x0 = -0.5 * period_m;
  // The fringe seen at the same target points, from three camera positions along x.
  std::vector<double> xs;
  for (double x = -0.06; x <= 0.06; x += 0.0005) {
    xs.push_back(x);
  }
  const auto profile_at = [&](double cam_x) {
    const Pose pose = level_pose(cam_x, y, h);
    const Plane img = bench.render(pose);
    const ViewGeometry g(bench.cam.model, pose);
    std::vector<double> v;
    for (double x : xs) {
      const auto px = g.pixel_of(Vec3(x, y, 0));
      v.push_back(img.bilinear(px->x(), px->y()));
    }
    return v;
  };
  const double ph0 = fringe_phase(xs, profile_at(x0), period_m);
  const double ph_full = fringe_phase(xs, profile_at(x0 + period_m), period_m);
  const double ph_half = fringe_phase(xs, profile_at(x0 + 0.5 * period_m), period_m);
  const auto wrap = [](double d) { return d - std::round(d); };
  EXPECT_NEAR(wrap(ph_full - ph0), 0.0, 0.03) << "periods";
  EXPECT_NEAR(std::fabs(wrap(ph_half - ph0)), 0.5, 0.03) << "periods";
}

// Intensity-weighted centroid of the red excess R − (G + B)/2 in a disc around `guess`.
Vec2 red_centroid(const std::vector<std::uint8_t>& rgb, int W, int H, const Vec2& guess,
                  double radius) {
  double sw = 0, sx = 0, sy = 0;
  for (int v = static_cast<int>(guess.y() - radius); v <= guess.y() + radius; ++v) {
    for (int u = static_cast<int>(guess.x() - radius); u <= guess.x() + radius; ++u) {
      if (u < 0 || v < 0 || u >= W || v >= H || (Vec2(u, v) - guess).norm() > radius) {
        continue;
      }
      const std::uint8_t* p = &rgb[3 * (static_cast<std::size_t>(v) * W + u)];
      const double e = p[0] - 0.5 * (p[1] + p[2]);
      sw += e;
      sx += e * u;
      sy += e * v;
    }
  }
  return {sx / sw, sy / sw};
}

TEST(MoirePhysics, LightCentroidsAreTheProjectedCentres) {
  MoireBench bench;
  const int W = bench.cam.model.width(), H = bench.cam.model.height();
  struct Case {
    double altitude, roll, pitch, yaw;
    bool noise;
  };
  // The envelope of SPEC §3: 0.30–0.90 m, roll/pitch to ±30°, any yaw.
  const Case cases[] = {
      {0.30, 0, 0, 0, false},     {0.6, 0, 0, 0, false},      {0.9, 0, 0, 0, false},
      {0.5, 20, 0, 0, false},     {0.6, 0, -30, 0, false},    {0.7, 0, 0, 45, false},
      {0.5, 10, -15, 120, false}, {0.8, -30, 10, 250, false}, {0.5, 5, 5, 200, true}};
  double worst = 0;
  for (const Case& c : cases) {
    RenderRequest req;
    req.target_from_body = aimed_pose(c.altitude, c.roll, c.pitch, c.yaw);
    req.noise = c.noise;
    // With noise, the centroid's own scatter (~0.1 px) is averaged over a few frames: the test
    // is about the renderer's bias, not about one frame's noise.
    const int frames = c.noise ? 6 : 1;
    std::array<Vec2, 5> sum;
    sum.fill(Vec2::Zero());
    RenderStats st;
    for (int k = 0; k < frames; ++k) {
      req.seed = 100 + k;
      const auto f = bench.renderer.render(req, &st);
      for (int i = 0; i < 5; ++i) {
        ASSERT_TRUE(st.light_in_view[i]);
        // Search radius: the disc's projected radius plus the blur.
        const double radius = 600.0 * 0.005 / c.altitude * 1.2 + 3 * 1.1 + 1.5;
        sum[i] += red_centroid(f, W, H, st.light_px[i], radius);
      }
    }
    for (int i = 0; i < 5; ++i) {
      const double err = (sum[i] / frames - st.light_px[i]).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 0.2) << "light "
                          << "ABCDE"[i] << " altitude " << c.altitude << " rpy " << c.roll << " "
                          << c.pitch << " " << c.yaw;
    }
  }
  RecordProperty("worst_light_centroid_px", std::to_string(worst));
}

TEST(MoirePhysics, HotspotsMoveTheBrightnessCentroid) {
  // Issue 4's realistic lights: offsets of the brightness centroid that bias a blob centroid
  // by a fraction of a pixel to about 1.5 px, at exactly the requested place.
  MoireBench bench;
  const int W = bench.cam.model.width(), H = bench.cam.model.height();
  RenderRequest req;
  req.target_from_body = aimed_pose(0.4, 5, -5, 10);
  req.noise = false;
  req.exposure_gain = 0.5;  // keep the brightest hotspot below full scale
  req.moire.lights = random_light_appearance(21, 0.0012, 0.25);
  req.moire.lights[0].hotspot_offset_m = Vec2(0.001, 0.0);  // 1 mm ≈ 1.5 px at 0.4 m
  RenderStats st;
  const auto f = bench.renderer.render(req, &st);
  EXPECT_EQ(st.saturated_values, 0u);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(st.light_in_view[i]);
    const Vec2 centroid = red_centroid(f, W, H, st.light_px[i], 600.0 * 0.005 / 0.4 * 1.4 + 5);
    EXPECT_LT((centroid - st.light_centroid_px[i]).norm(), 0.2) << "light "
                                                                << "ABCDE"[i];
  }
  const double bias_a = (st.light_centroid_px[0] - st.light_px[0]).norm();
  EXPECT_GT(bias_a, 1.2);
  EXPECT_LT(bias_a, 1.8);
}

TEST(MoirePhysics, SupersamplingHasConverged) {
  // 2×2 sub-pixel rays (the default) against 6×6 at the lowest altitude, where the coarse
  // carrier is resolved and edges are sharpest: the windows must agree to a few DN.
  MoireBench bench;
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.0, 0.0, -0.30, 8, -6, 15);
  req.noise = false;
  const auto a = bench.renderer.render(req);
  req.supersample = 6;
  const auto b = bench.renderer.render(req);
  double sum = 0;
  int n = 0, big = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const int d = std::abs(int(a[i]) - int(b[i]));
    sum += d;
    ++n;
    big += d > 12;
  }
  EXPECT_LT(sum / n, 0.5);
  EXPECT_LT(big, n / 1000);
}

}  // namespace
}  // namespace deckhand::render
