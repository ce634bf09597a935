// Accuracy of the H-marker estimator on renderer sequences (issue 5), on the same frames for:
//   lines            the product (EDLines → cascade → identification → PnP → joint edge
//                    refinement), tracking on
//   lines, acquire   the same with tracking off (every frame found from scratch)
//   corners          the corners-only baseline (threshold, contour, polygon corners, PnP)
// next to Lin et al.'s flight figures and the goals; then the heavy-occlusion condition
// (40–80 % of the H hidden, the ring cue's case) with the ring cue on and off. Prints the markdown
// section of docs/accuracy.md; with --write FILE replaces the section between the hmarker markers
// in FILE:
//   build/release/bench/hmarker_accuracy --write docs/accuracy.md
// Options: --frames N (per marker condition, default 200), --free N (marker-free frames, 400),
// --seed S.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "evaluate.h"
#include "scenarios.h"
#include "vision/hmarker/hmarker_estimator.h"

using namespace deckhand;
using namespace deckhand::hmarker;
using namespace deckhand::hmarker::test;

namespace {

struct Method {
  const char* name;
  HMarkerSettings settings;
};

std::string fmt(double v, int prec) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 200, free_frames = 400;
  std::uint64_t seed = 2024;
  std::string write_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--free" && i + 1 < argc) {
      free_frames = std::atoi(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--write" && i + 1 < argc) {
      write_path = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--frames N] [--free N] [--seed S] [--write FILE]\n",
                   argv[0]);
      return 2;
    }
  }
  Scenes scenes(DECKHAND_SOURCE_DIR);
  std::vector<Method> methods(4);
  methods[0].name = "lines (product)";
  methods[1].name = "lines, no tracking";
  methods[1].settings.detector.tracking = false;
  methods[2].name = "corners (baseline)";
  methods[2].settings.mode = HMarkerMode::kCorners;
  // The cascade constants `deckhand hmarker calibrate` measured for this camera and target.
  methods[3].name = "lines, calibrated cascade";
  methods[3].settings.detector.cascade = load_cascade_file(
      std::string(DECKHAND_SOURCE_DIR) + "/config/cascades/cam-pelican_h1.cascade.toml");
  const Condition conds[4] = {Condition::kClean, Condition::kOccluded, Condition::kHard,
                              Condition::kMarkerFree};
  AccuracyStats stats[4][4];
  double occluded_min = 1, occluded_max = 0;
  for (int c = 0; c < 4; ++c) {
    const int n = conds[c] == Condition::kMarkerFree ? free_frames : frames;
    const auto seq = make_sequence(conds[c], n, seed + static_cast<std::uint64_t>(c), scenes.target,
                                   scenes.camera.model);
    std::vector<std::unique_ptr<PoseEstimator>> est;
    for (const Method& m : methods) {
      est.push_back(make_h_marker_estimator(scenes.camera, scenes.target, m.settings));
    }
    for (int i = 0; i < n; ++i) {
      render::RenderStats rs;
      const auto img = scenes.render(seq[static_cast<std::size_t>(i)], &rs);
      if (conds[c] == Condition::kOccluded) {
        occluded_min = std::min(occluded_min, rs.h_occluded_fraction);
        occluded_max = std::max(occluded_max, rs.h_occluded_fraction);
      }
      const ImageView v = make_view(img, PixelFormat::kGrey, 752, 480);
      const std::int64_t t_ns = static_cast<std::int64_t>(i) * 50'000'000;  // 20 fps
      for (std::size_t k = 0; k < est.size(); ++k) {
        const VisionMeasurement m = est[k]->process(v, static_cast<std::uint64_t>(i), t_ns);
        stats[c][k].add(m, seq[static_cast<std::size_t>(i)].request.target_from_body);
      }
    }
    std::fprintf(stderr, "%s: done (%d frames)\n", condition_name(conds[c]), n);
  }
  // Heavy occlusion: blocks of 6 clean then 19 occluded frames; the ring cue against the same
  // product without it. Statistics over the occluded frames only, and over the ring-only fixes.
  std::vector<Method> heavy(2);
  heavy[0].name = "lines + ring cue (product)";
  heavy[1].name = "lines, ring cue off";
  heavy[1].settings.ring_cue = false;
  AccuracyStats heavy_occ[2], heavy_ring;
  double heavy_min = 1, heavy_max = 0;
  {
    const auto seq = make_sequence(Condition::kHeavyOcclusion, frames, seed + 4, scenes.target,
                                   scenes.camera.model);
    std::vector<std::unique_ptr<PoseEstimator>> est;
    for (const Method& m : heavy) {
      est.push_back(make_h_marker_estimator(scenes.camera, scenes.target, m.settings));
    }
    for (int i = 0; i < frames; ++i) {
      render::RenderStats rs;
      const auto img = scenes.render(seq[static_cast<std::size_t>(i)], &rs);
      const bool occluded = i % kHeavyBlock >= kHeavyClean;
      if (occluded) {
        heavy_min = std::min(heavy_min, rs.h_occluded_fraction);
        heavy_max = std::max(heavy_max, rs.h_occluded_fraction);
      }
      const ImageView v = make_view(img, PixelFormat::kGrey, 752, 480);
      const std::int64_t t_ns = static_cast<std::int64_t>(i) * 50'000'000;
      const Pose& truth = seq[static_cast<std::size_t>(i)].request.target_from_body;
      for (std::size_t k = 0; k < est.size(); ++k) {
        const VisionMeasurement m = est[k]->process(v, static_cast<std::uint64_t>(i), t_ns);
        if (occluded) {
          heavy_occ[k].add(m, truth);
        }
        if (k == 0 && m.ok() && (m.flags & kFlagRingOnly)) {
          heavy_ring.add(m, truth);
        }
      }
    }
    std::fprintf(stderr, "heavy-occlusion: done (%d frames)\n", frames);
  }
  std::ostringstream o;
  o << "<!-- hmarker:begin (generated by build/release/bench/hmarker_accuracy --write "
       "docs/accuracy.md; do not edit by hand) -->\n";
  o << "## H marker: detection and pose accuracy (`bench/hmarker/hmarker_accuracy`)\n\n";
  o << "Renderer sequences (`src/render`, H-1 on cam-pelican, 752×480 GREY, 20 fps, seed " << seed
    << "): the camera's distance along its axis sweeps 1.0–2.6 m twice, the deck rolls and "
       "pitches up to ±15°, yaw turns through a full circle, the H stays in view. "
    << frames << " frames per marker condition, " << free_frames
    << " marker-free frames. Conditions: **clean** (camera file sensor: read noise 4 DN, PSF σ "
       "1.1 px, paint 230 on a textured deck of 40); **occluded** (one or two occluder "
       "rectangles above the deck hiding "
    << fmt(100 * occluded_min, 0) << "–" << fmt(100 * occluded_max, 0)
    << " % of the H's area as seen by the camera, plus 12 clutter shapes); **hard** (paint 150 on "
       "a deck of 60, worn paint, a specular glare patch, 20–40 rain streaks, read noise 4–6 DN, "
       "PSF σ 1.1 px, illumination gradient ±50–80 % across the image, 6 clutter shapes); "
       "**marker-free** (16 clutter shapes, a third of the frames with the ring alone, some "
       "with rain and glare). Errors are of the body pose in the deck frame T (SPEC §1); yaw "
       "is compared modulo 180° (the H's symmetry, SPEC §4), and x/y with the same half-turn "
       "labelling. RMSE over the frames with a detection.\n\n";
  o << "| condition | method | detected | x [cm] | y [cm] | z [cm] | roll [°] | pitch [°] | "
       "yaw [°] |\n|---|---|---|---|---|---|---|---|---|\n";
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 4; ++k) {
      const AccuracyStats& s = stats[c][k];
      o << "| " << condition_name(conds[c]) << " | " << methods[static_cast<std::size_t>(k)].name
        << " | " << fmt(100 * s.detection_rate(), 1) << " % | " << fmt(100 * s.rmse(0), 2) << " | "
        << fmt(100 * s.rmse(1), 2) << " | " << fmt(100 * s.rmse(2), 2) << " | "
        << fmt(rad_to_deg(s.rmse(3)), 3) << " | " << fmt(rad_to_deg(s.rmse(4)), 3) << " | "
        << fmt(rad_to_deg(s.rmse(5)), 3) << " |\n";
    }
  }
  o << "| flight, 1.8 m | Lin et al., raw vision | – | 4.06 | 3.61 | 3.52 | 2.62 | 5.26 | 0.45 |\n";
  o << "| clean | issue goal | – | < 0.3 | < 0.3 | < 0.3 | < 0.1 | < 0.1 | < 0.05 |\n";
  o << "| occluded | issue goal | ≥ 95 % | < 1 | < 1 | < 1 | < 0.5 | < 0.5 | < 0.5 |\n";
  o << "| hard | issue goal | ≥ 95 % | < 1.3 | < 1.3 | – | < 0.4 | < 0.4 | – |\n\n";
  o << "| marker-free frames | method | false detections |\n|---|---|---|\n";
  for (int k = 0; k < 4; ++k) {
    const AccuracyStats& s = stats[3][k];
    o << "| " << s.frames << " | " << methods[static_cast<std::size_t>(k)].name << " | "
      << s.detected << " (" << fmt(100 * s.detection_rate(), 2) << " %) |\n";
  }
  o << "| | issue goal | < 0.5 % |\n\n";
  o << "Heavy occlusion (the ring cue, `ring_cue.h`): " << frames
    << " frames in blocks of 6 clean and 19 occluded (one or two rectangles hiding "
    << fmt(100 * heavy_min, 0) << "–" << fmt(100 * heavy_max, 0)
    << " % of the H, fixed for the block; 8 clutter shapes; the flight slowed to the rates of a "
       "30 s sequence). Statistics over the occluded frames; the ring-only row over the fixes "
       "flagged `kFlagRingOnly` (yaw carried from the last H fix at its last rate, no IMU here: "
       "its "
       "error also swings x/y about the ring's centre).\n\n";
  o << "| condition | method | detected | x [cm] | y [cm] | z [cm] | roll [°] | pitch [°] | "
       "yaw [°] |\n|---|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const char* method, const AccuracyStats& s, const std::string& detected) {
    o << "| heavy-occlusion | " << method << " | " << detected << " | " << fmt(100 * s.rmse(0), 2)
      << " | " << fmt(100 * s.rmse(1), 2) << " | " << fmt(100 * s.rmse(2), 2) << " | "
      << fmt(rad_to_deg(s.rmse(3)), 3) << " | " << fmt(rad_to_deg(s.rmse(4)), 3) << " | "
      << fmt(rad_to_deg(s.rmse(5)), 3) << " |\n";
  };
  for (int k = 0; k < 2; ++k) {
    row(heavy[static_cast<std::size_t>(k)].name, heavy_occ[k],
        fmt(100 * heavy_occ[k].detection_rate(), 1) + " %");
  }
  row("ring-only fixes", heavy_ring, std::to_string(heavy_ring.detected) + " fixes");
  o << "\n";
  o << "<!-- hmarker:end -->\n";
  const std::string section = o.str();
  std::fputs(section.c_str(), stdout);
  if (!write_path.empty()) {
    std::ifstream in(write_path);
    std::stringstream buf;
    buf << in.rdbuf();
    std::string doc = buf.str();
    const auto b = doc.find("<!-- hmarker:begin");
    const auto e = doc.find("<!-- hmarker:end -->");
    if (b != std::string::npos && e != std::string::npos && e > b) {
      doc.replace(b, e + std::strlen("<!-- hmarker:end -->\n") - b, section);
    } else {
      if (!doc.empty() && doc.back() != '\n') {
        doc += "\n";
      }
      doc += "\n" + section;
    }
    std::ofstream out(write_path);
    out << doc;
  }
  return 0;
}
