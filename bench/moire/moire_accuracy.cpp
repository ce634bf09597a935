// Accuracy of the moiré estimator in the paper's Table 1 conditions (issue 4), on renderer
// frames with the realistic settings, for three methods on the same frames:
//   moire        the product (lights → PnP → fringes → attitude → position)
//   lights-only  the PnP baseline on the five light centroids
//   paper        the paper's own formulas on our measurements: x, y from eq. 10, z from eq. 1,
//                yaw from eq. 17 (roll/pitch: the paper uses the principal-point phase, which is
//                what the moiré method does)
// Prints the markdown section of docs/accuracy.md; with --write FILE replaces the section
// between the moire markers in FILE (one command regenerates the table:
//   build/release/bench/moire_accuracy --write docs/accuracy.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/moire/moire_scenes.h"

using namespace deckhand;
using namespace deckhand::moire;

namespace {

struct Band {
  const char* name;
  double lo, hi;
};
constexpr Band kBands[3] = {
    {"30–51 cm", 0.30, 0.51}, {"51–66 cm", 0.51, 0.66}, {"66–90 cm", 0.66, 0.90}};
constexpr double kTilts[2] = {5.0, 30.0};
// Paper Table 1 (cm², deg²): [tilt class][band] for Z, X, Y, yaw, roll, pitch.
constexpr double kPaper[2][3][6] = {{{2.19, 0.69, 0.34, 0.94, 1.53, 0.62},
                                     {3.37, 0.58, 0.42, 1.55, 0.51, 0.88},
                                     {5.26, 0.65, 0.54, 1.22, 0.27, 0.75}},
                                    {{2.43, 1.17, 0.66, 3.59, 1.39, 0.57},
                                     {4.22, 1.40, 0.87, 2.52, 1.77, 0.65},
                                     {7.10, 1.31, 0.76, 0.97, 1.20, 0.59}}};
// Our column order: X, Y, Z, roll, pitch, yaw → paper index.
constexpr int kPaperIndex[6] = {1, 2, 0, 4, 5, 3};
constexpr const char* kAxis[6] = {"X", "Y", "Z", "roll", "pitch", "yaw"};

struct Stats {
  std::vector<double> e[6];
  int frames = 0, lost = 0;
  void add(const double* err) {
    for (int i = 0; i < 6; ++i) {
      if (std::isfinite(err[i])) {
        e[i].push_back(err[i]);
      }
    }
  }
  double variance(int i) const {
    const auto& v = e[i];
    if (v.size() < 2) {
      return std::nan("");
    }
    double m = 0;
    for (double x : v)
      m += x;
    m /= v.size();
    double s = 0;
    for (double x : v)
      s += (x - m) * (x - m);
    return s / (v.size() - 1);
  }
  double rms(int i) const {
    double s = 0;
    for (double x : e[i])
      s += x * x;
    return e[i].empty() ? std::nan("") : std::sqrt(s / static_cast<double>(e[i].size()));
  }
};

// Units of the table: cm for X, Y, Z; degrees for angles.
void errors_of(const Pose& got, const Pose& truth, double* out) {
  const test::PoseError p = test::pose_error(got, truth);
  for (int i = 0; i < 3; ++i)
    out[i] = p.e[i] * 100.0;
  for (int i = 3; i < 6; ++i)
    out[i] = p.e[i];
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v))
    return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

// --options: the measurements behind the estimator's defaults (docs/moire.md): the same scenes
// through each variant of one setting at a time.
int measure_options(int frames, std::uint64_t seed) {
  const TargetFile tf = test::mt1();
  const MoireTarget& mt = test::moire_of(tf);
  struct Variant {
    const char* name;
    PixelFormat format;
    MoireSettings s;
  };
  std::vector<Variant> v;
  auto add = [&](const char* n, PixelFormat f, auto&& edit) {
    MoireSettings s;
    edit(s);
    v.push_back({n, f, s});
  };
  add("YUYV luma, gamma linearised, least squares (default)", PixelFormat::kYuyv,
      [](MoireSettings&) {});
  add("YUYV luma, no linearisation", PixelFormat::kYuyv,
      [](MoireSettings& s) { s.linearize_gamma = false; });
  add("YUYV, DC by mean removal", PixelFormat::kYuyv,
      [](MoireSettings& s) { s.phase.dc = DcHandling::kMeanRemoval; });
  add("YUYV, plain DFT (no DC handling)", PixelFormat::kYuyv,
      [](MoireSettings& s) { s.phase.dc = DcHandling::kNone; });
  add("YUYV, small-angle refraction (paper's k = n)", PixelFormat::kYuyv,
      [](MoireSettings& s) { s.refraction = RefractionModel::kSmallAngle; });
  add("YUYV, 3 lines per window", PixelFormat::kYuyv, [](MoireSettings& s) { s.plan.lines = 3; });
  add("YUYV, 8 lines, 48 segments per line", PixelFormat::kYuyv, [](MoireSettings& s) {
    s.plan.lines = 8;
    s.plan.max_segments_per_line = 48;
  });
  add("RGB24 luma", PixelFormat::kRgb24,
      [](MoireSettings& s) { s.channel = SampleChannel::kLuma; });
  add("RGB24 band sum R+G+B (the paper's; default)", PixelFormat::kRgb24, [](MoireSettings&) {});
  add("RGB24 green only", PixelFormat::kRgb24,
      [](MoireSettings& s) { s.channel = SampleChannel::kGreen; });
  std::printf(
      "| variant | lateral RMSE (mm) | roll/pitch RMSE (°) | fine-window phase σ (mrad) | lost "
      "|\n");
  std::printf("|---|---|---|---|---|\n");
  for (const Variant& var : v) {
    const CameraFile cam = test::cam_moire(var.format);
    render::Renderer renderer(cam, tf);
    MoireEstimator est(cam.model, cam.sensor, mt, CameraMount::spec_default(), var.s);
    std::vector<std::uint8_t> frame(renderer.frame_bytes());
    const ImageView view =
        make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height());
    std::mt19937_64 rng(seed);
    test::SceneClass c;
    c.tilt_max_deg = 30;
    double lat2 = 0, tilt2 = 0, sig = 0;
    int n = 0, nsig = 0, lost = 0;
    for (int i = 0; i < frames; ++i) {
      const test::Scene s = test::random_scene(rng, c, cam.model, mt);
      renderer.render_into(s.request, frame);
      est.reset();
      const VisionMeasurement m = est.process(view, 0, 0);
      if (!m.ok()) {
        ++lost;
        continue;
      }
      const test::PoseError e = test::pose_error(m.target_from_body, s.truth);
      lat2 += e.e[0] * e.e[0] + e.e[1] * e.e[1];
      tilt2 += 0.5 * (e.e[3] * e.e[3] + e.e[4] * e.e[4]);
      ++n;
      for (int w : {kFx, kFy}) {
        if (est.detail().phases[static_cast<std::size_t>(w)].valid) {
          sig += est.detail().phases[static_cast<std::size_t>(w)].sigma_rad;
          ++nsig;
        }
      }
    }
    std::printf("| %s | %.3f | %.4f | %.2f | %d/%d |\n", var.name, std::sqrt(lat2 / n) * 1e3,
                std::sqrt(tilt2 / n), sig / nsig * 1e3, lost, frames);
    std::fflush(stdout);
  }
  return 0;
}

// --sigma: does the reported 1σ keep its promise (issue 18)? Per altitude band and axis, the
// median |error|/σ (an honest Gaussian σ gives 0.67; the goal band is 0.4–1.0) and the share of
// errors within 5σ (goal ≥ 99.9 %), over the same random scenes as the Table 1 sweep, every
// tilt class, the frames replayed in a seeded random order through one estimator (history on)
// and again each alone.
int measure_sigma(int frames, std::uint64_t seed) {
  const CameraFile cam = test::cam_moire(PixelFormat::kYuyv);
  const TargetFile tf = test::mt1();
  const MoireTarget& mt = test::moire_of(tf);
  render::Renderer renderer(cam, tf);
  MoireEstimator est(cam.model, cam.sensor, mt, CameraMount::spec_default(), MoireSettings{});
  std::vector<std::uint8_t> frame(renderer.frame_bytes());
  const ImageView view =
      make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height());
  std::mt19937_64 rng(seed);
  struct Item {
    test::Scene scene;
    int band;
  };
  std::vector<Item> items;
  for (int t = 0; t < 2; ++t) {
    for (int b = 0; b < 3; ++b) {
      test::SceneClass c;
      c.altitude_lo_m = kBands[b].lo;
      c.altitude_hi_m = kBands[b].hi;
      c.tilt_max_deg = kTilts[t];
      for (int i = 0; i < frames; ++i) {
        items.push_back({test::random_scene(rng, c, cam.model, mt), b});
      }
    }
  }
  std::shuffle(items.begin(), items.end(), rng);
  std::vector<double> ratio[2][4][6];  // [history][band, 3 = all][axis]
  int lost[2] = {0, 0}, flagged[2] = {0, 0};
  std::vector<double> pnp_ratio[6];
  double worst_check = 0;
  for (int pass = 0; pass < 2; ++pass) {
    est.reset();
    for (std::size_t i = 0; i < items.size(); ++i) {
      renderer.render_into(items[i].scene.request, frame);
      if (pass == 1) {
        est.reset();
      }
      const VisionMeasurement m = est.process(view, i, static_cast<std::int64_t>(i) * 33'333'333);
      if (!m.ok()) {
        ++lost[pass];
        continue;
      }
      flagged[pass] += (m.flags & (kFlagCrossCheckResolved | kFlagHistoryDropped)) != 0 ? 1 : 0;
      const test::PoseError e = test::pose_error(m.target_from_body, items[i].scene.truth);
      for (int a = 0; a < 6; ++a) {
        const double err = a < 3 ? e.e[a] : deg_to_rad(e.e[a]);
        const double sig = std::sqrt(m.covariance(a, a));
        const double r = std::abs(err) / sig;
        ratio[pass][items[i].band][a].push_back(r);
        ratio[pass][3][a].push_back(r);
      }
      if (pass == 1) {
        // The lights-only PnP pose against its own σ (the cross-check's other side).
        Pose pnp;
        pnp.p = Vec3(m.extra[kColPnpX], m.extra[kColPnpY], m.extra[kColPnpZ]);
        pnp.R = rotation_from_euler({deg_to_rad(m.extra[kColPnpRoll]),
                                     deg_to_rad(m.extra[kColPnpPitch]),
                                     deg_to_rad(m.extra[kColPnpYaw])});
        const test::PoseError ep = test::pose_error(pnp, items[i].scene.truth);
        for (int a = 0; a < 6; ++a) {
          const double err = a < 3 ? ep.e[a] : deg_to_rad(ep.e[a]);
          const double sig = std::sqrt(
              est.detail().cov_pnp[static_cast<std::size_t>(a)][static_cast<std::size_t>(a)]);
          pnp_ratio[a].push_back(std::abs(err) / sig);
        }
        worst_check = std::max(worst_check, m.extra[kColCrossCheck]);
      }
    }
  }
  auto median = [](std::vector<double> v) {
    if (v.empty())
      return std::nan("");
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  auto within = [](const std::vector<double>& v, double k) {
    std::size_t n = 0;
    for (double r : v)
      n += r <= k ? 1 : 0;
    return v.empty() ? std::nan("") : 100.0 * n / v.size();
  };
  for (int pass = 0; pass < 2; ++pass) {
    std::printf("\n%s, %zu frames (lost %d, flagged %d)\n\n",
                pass == 0 ? "history on, frames in random order" : "each frame alone", items.size(),
                lost[pass], flagged[pass]);
    std::printf(
        "| band | figure | x | y | z | roll | pitch | yaw |\n|---|---|---|---|---|---|---|---|\n");
    for (int b = 0; b < 4; ++b) {
      const char* name = b < 3 ? kBands[b].name : "all";
      std::printf("| %s | median \\|e\\|/σ |", name);
      for (int a = 0; a < 6; ++a)
        std::printf(" %.2f |", median(ratio[pass][b][a]));
      std::printf("\n| | within 5σ |");
      for (int a = 0; a < 6; ++a)
        std::printf(" %.2f %% |", within(ratio[pass][b][a], 5.0));
      std::printf("\n| | max \\|e\\|/σ |");
      for (int a = 0; a < 6; ++a) {
        const auto& v = ratio[pass][b][a];
        std::printf(" %.1f |", v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()));
      }
      std::printf("\n");
    }
  }
  std::printf("\nlights-only PnP against its own σ (each frame alone): median |e|/σ");
  for (int a = 0; a < 6; ++a)
    std::printf(" %.2f", median(pnp_ratio[a]));
  std::printf("; within 4σ %%");
  for (int a = 0; a < 6; ++a)
    std::printf(" %.2f", within(pnp_ratio[a], 4.0));
  std::printf("\nworst cross-check ratio (each frame alone): %.2f\n", worst_check);
  return 0;
}

int main(int argc, char** argv) {
  int frames = 100;
  std::string write_path;
  std::uint64_t seed = 2024;
  bool options = false, sigma = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--write") && i + 1 < argc)
      write_path = argv[++i];
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--options"))
      options = true;
    else if (!std::strcmp(argv[i], "--sigma"))
      sigma = true;
    else {
      std::fprintf(
          stderr,
          "usage: %s [--frames N per cell] [--seed S] [--write docs/accuracy.md] [--options] "
          "[--sigma]\n",
          argv[0]);
      return 2;
    }
  }
  if (options) {
    return measure_options(frames, seed);
  }
  if (sigma) {
    return measure_sigma(frames, seed);
  }
  const CameraFile cam = test::cam_moire(PixelFormat::kYuyv);
  const TargetFile tf = test::mt1();
  const MoireTarget& mt = test::moire_of(tf);
  render::Renderer renderer(cam, tf);
  MoireEstimator est(cam.model, cam.sensor, mt, CameraMount::spec_default(), MoireSettings{});
  std::vector<std::uint8_t> frame(renderer.frame_bytes());
  const ImageView view =
      make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height());

  Stats cells[3][2][3];  // [method][tilt][band]
  Stats tracked[2];      // [tilt]: the product with history, frames in a seeded random order
  struct Kept {
    render::RenderRequest request;
    Pose truth;
    int tilt;
  };
  std::vector<Kept> kept;
  std::mt19937_64 rng(seed);
  for (int t = 0; t < 2; ++t) {
    for (int b = 0; b < 3; ++b) {
      test::SceneClass c;
      c.altitude_lo_m = kBands[b].lo;
      c.altitude_hi_m = kBands[b].hi;
      c.tilt_max_deg = kTilts[t];
      c.realistic = true;
      for (int i = 0; i < frames; ++i) {
        const test::Scene s = test::random_scene(rng, c, cam.model, mt);
        kept.push_back({s.request, s.truth, t});
        renderer.render_into(s.request, frame);
        est.reset();  // single frames: no history helps any method
        const VisionMeasurement m = est.process(view, static_cast<std::uint64_t>(i), 0);
        for (int k = 0; k < 3; ++k) {
          ++cells[k][t][b].frames;
        }
        if (!m.ok()) {
          for (int k = 0; k < 3; ++k)
            ++cells[k][t][b].lost;
          continue;
        }
        double e[6];
        errors_of(m.target_from_body, s.truth, e);
        cells[0][t][b].add(e);
        // Lights-only PnP: the same frame's PnP pose (identical to mode = lights-only).
        Pose pnp;
        pnp.p = Vec3(m.extra[kColPnpX], m.extra[kColPnpY], m.extra[kColPnpZ]);
        pnp.R = rotation_from_euler({deg_to_rad(m.extra[kColPnpRoll]),
                                     deg_to_rad(m.extra[kColPnpPitch]),
                                     deg_to_rad(m.extra[kColPnpYaw])});
        errors_of(pnp, s.truth, e);
        cells[1][t][b].add(e);
        // Paper formulas (camera at the CG, so camera x, y = body x, y).
        const Vec3 cam_true = test::camera_position(s.truth);
        const EulerZyx te = det_euler_from_rotation(s.truth.R);
        double p[6] = {(m.extra[kColXEq10] - cam_true.x()) * 100.0,
                       (m.extra[kColYEq10] - cam_true.y()) * 100.0,
                       (m.extra[kColZEq1] - s.truth.p.z()) * 100.0,
                       NAN,
                       NAN,
                       rad_to_deg(det_wrap_pi(deg_to_rad(m.extra[kColYawEq17]) - te.yaw_rad))};
        cells[2][t][b].add(p);
      }
      std::fprintf(stderr, "tilt ±%g° %s: done\n", kTilts[t], kBands[b].name);
    }
  }

  // History on (issue 18): the same frames shuffled, 33 ms apart, through one estimator.
  std::shuffle(kept.begin(), kept.end(), rng);
  int tracked_lost[2] = {0, 0}, tracked_frames[2] = {0, 0};
  est.reset();
  for (std::size_t i = 0; i < kept.size(); ++i) {
    renderer.render_into(kept[i].request, frame);
    const VisionMeasurement m = est.process(view, i, static_cast<std::int64_t>(i) * 33'333'333);
    ++tracked_frames[kept[i].tilt];
    if (!m.ok()) {
      ++tracked_lost[kept[i].tilt];
      continue;
    }
    double e[6];
    errors_of(m.target_from_body, kept[i].truth, e);
    tracked[kept[i].tilt].add(e);
  }

  std::ostringstream o;
  o << "<!-- moire:begin (generated by build/release/bench/moire_accuracy --write "
       "docs/accuracy.md) -->\n";
  o << "## Moiré estimator (issue 4)\n\n";
  o << "Renderer frames (`src/render`), camera `cam-moire` 640×480 YUYV, target MT-1, the issue's "
       "realistic settings: per-light hotspot offsets up to 1.2 mm and brightness ±30 % "
       "(`random_light_appearance`), read noise 5 DN, PSF σ 1.1 px, gamma 2.2, motion blur (up to "
       "0.3 m/s and 20 °/s during the 8 ms exposure). Random body poses: altitude uniform in the "
       "band, "
       "roll and pitch uniform in ±5° or ±30°, any yaw, any lateral offset that keeps all five "
       "lights "
       "in view. "
    << frames << " frames per cell, seed " << seed
    << ", each frame alone (no tracking history); the RMSE table repeats the product with "
       "history on, the same frames in a seeded random order 33 ms apart through one estimator "
       "(every frame a jump: issue 18). Error **variance** as in the paper's Table 1: "
       "X, Y, Z in cm², angles in deg². `paper` and `goal` are the paper's Table 1 value and a "
       "quarter of it; ✓ marks a cell at or under the goal.\n\n";
  const char* methods[3] = {"moiré", "lights-only PnP", "paper eqs. 1, 10, 17"};
  for (int t = 0; t < 2; ++t) {
    o << "### Attitude ±" << kTilts[t] << "°\n\n";
    o << "| altitude | axis | moiré | lights-only PnP | paper eqs. | paper Table 1 | goal (¼) |\n";
    o << "|---|---|---|---|---|---|---|\n";
    for (int b = 0; b < 3; ++b) {
      for (int a = 0; a < 6; ++a) {
        const double paper = kPaper[t][b][kPaperIndex[a]];
        const double goal = paper / 4;
        const double v0 = cells[0][t][b].variance(a);
        o << "| " << (a == 0 ? kBands[b].name : "") << " | " << kAxis[a] << " | " << fmt(v0, 4)
          << (v0 <= goal ? " ✓" : " ✗") << " | " << fmt(cells[1][t][b].variance(a), 4) << " | "
          << fmt(cells[2][t][b].variance(a), 4) << " | " << fmt(paper, 2) << " | " << fmt(goal, 3)
          << " |\n";
      }
    }
    o << "\n";
  }
  o << "### RMSE and the 2× goal\n\n";
  o << "| attitude | method | lateral RMSE (mm) | roll/pitch RMSE (°) | Z RMSE (mm) | yaw RMSE (°) "
       "| lost |\n";
  o << "|---|---|---|---|---|---|---|\n";
  double lat_rmse[2][2] = {}, tilt_rmse[2][2] = {};
  for (int t = 0; t < 2; ++t) {
    for (int k = 0; k < 3; ++k) {
      Stats all;
      int lost = 0, n = 0;
      for (int b = 0; b < 3; ++b) {
        for (int a = 0; a < 6; ++a) {
          all.e[a].insert(all.e[a].end(), cells[k][t][b].e[a].begin(), cells[k][t][b].e[a].end());
        }
        lost += cells[k][t][b].lost;
        n += cells[k][t][b].frames;
      }
      const double lat = std::hypot(all.rms(0), all.rms(1)) * 10.0;
      const double tilt = std::hypot(all.rms(3), all.rms(4)) / std::sqrt(2.0);
      if (k < 2) {
        lat_rmse[t][k] = lat;
        tilt_rmse[t][k] = tilt;
      }
      o << "| ±" << kTilts[t] << "° | " << methods[k] << " | " << fmt(lat, 2) << " | "
        << (k == 2 ? "–" : fmt(tilt, 3)) << " | " << fmt(all.rms(2) * 10.0, 2) << " | "
        << fmt(all.rms(5), 3) << " | " << lost << "/" << n << " |\n";
      if (k == 0) {
        const Stats& h = tracked[t];
        o << "| ±" << kTilts[t] << "° | moiré, history on (frames shuffled) | "
          << fmt(std::hypot(h.rms(0), h.rms(1)) * 10.0, 2) << " | "
          << fmt(std::hypot(h.rms(3), h.rms(4)) / std::sqrt(2.0), 3) << " | "
          << fmt(h.rms(2) * 10.0, 2) << " | " << fmt(h.rms(5), 3) << " | " << tracked_lost[t] << "/"
          << tracked_frames[t] << " |\n";
      }
    }
  }
  o << "\nLateral RMSE is √(RMSE_x² + RMSE_y²); roll/pitch RMSE is the RMS of both angles. "
       "Lights-only PnP ÷ moiré: lateral "
    << fmt(lat_rmse[0][1] / lat_rmse[0][0], 1) << "× (±5°), "
    << fmt(lat_rmse[1][1] / lat_rmse[1][0], 1) << "× (±30°); roll/pitch "
    << fmt(tilt_rmse[0][1] / tilt_rmse[0][0], 1) << "× (±5°), "
    << fmt(tilt_rmse[1][1] / tilt_rmse[1][0], 1) << "× (±30°) (goal ≥ 2×).\n";
  o << "<!-- moire:end -->\n";
  const std::string section = o.str();
  std::fputs(section.c_str(), stdout);
  if (!write_path.empty()) {
    std::string doc;
    {
      std::ifstream in(write_path);
      std::stringstream ss;
      ss << in.rdbuf();
      doc = ss.str();
    }
    const auto b = doc.find("<!-- moire:begin");
    const auto e = doc.find("<!-- moire:end -->");
    if (b != std::string::npos && e != std::string::npos) {
      doc.replace(b, e + std::strlen("<!-- moire:end -->\n") - b, section);
    } else {
      if (doc.empty())
        doc = "# Accuracy\n\nEach estimator's section is generated by its own program.\n\n";
      doc += "\n" + section;
    }
    std::ofstream out(write_path);
    out << doc;
    std::fprintf(stderr, "wrote %s\n", write_path.c_str());
  }
  return 0;
}
