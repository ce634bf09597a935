// deckhand detect: the H marker on photographs — the first hour with a camera, a landing mat
// and a few photos (issue 19).
//
//   deckhand detect IMAGE... --camera CAM.toml --target TARGET.toml [--overlay DIR]
//       [-c/--config DAEMON.toml]
//
// JPEG, PNG or PGM, each image on its own (no tracking between them). One line per image: found
// or not, the body pose in the target frame T (SPEC §1) with its 1σ, the path that found it,
// the ring (used, measured, dropped) and the proportions the detector fitted against the target
// file's (so the file can be corrected); when not found, the reason. With --overlay,
// DIR/<name>.png: the image with the H's outline, the ring, the target's axes and the pose drawn. A
// summary line at the end. Exit 0 when every image was read (found or not), 2 when an image or
// option was bad (the other images are still processed).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cli/atomic_file.h"
#include "cli/command_registry.h"
#include "config/toml_reader.h"
#include "geometry/camera_file.h"
#include "imageio/image_file.h"
#include "imageio/overlay.h"
#include "vision/hmarker/hmarker_estimator.h"
#include "vision/hmarker/hmarker_settings.h"

namespace deckhand::cli {
namespace {

struct DetectOptions {
  std::vector<std::string> images;
  std::string camera, target, overlay_dir, config;
};

const char* reject_words(hmarker::Reject r) {
  switch (r) {
    case hmarker::Reject::kNone: return "none";
    case hmarker::Reject::kNoCandidate: return "no H-shaped region or segment pattern";
    case hmarker::Reject::kPnp: return "the corners gave no pose";
    case hmarker::Reject::kAltitude: return "distance outside min/max_altitude_m";
    case hmarker::Reject::kRefine: return "too few edge points on the outline";
    case hmarker::Reject::kInliers: return "the outline does not lie on the image's edges";
    case hmarker::Reject::kEdges: return "too few of the 12 edges seen";
    case hmarker::Reject::kSigma: return "edge residuals too large";
    case hmarker::Reject::kContrast: return "paint not brighter (darker) than the deck";
  }
  return "?";
}

std::string pct(double v) {
  if (!std::isfinite(v)) {
    return "n/a";
  }
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f%%", 100 * v);
  return b;
}

void draw_detection(imageio::RgbImage& img, const CameraModel& cam, const hmarker::HModel& file,
                    const hmarker::Detection& d, const std::string& caption) {
  using imageio::Rgb;
  const hmarker::HModel m = hmarker::with_proportions(file, d.width_m, d.stroke_m, d.crossbar_m,
                                                      d.ring_dropped ? 0 : d.ring_outer_m,
                                                      d.ring_dropped ? 0 : d.ring_width_m);
  auto px = [&](double x, double y) {
    const auto u = cam.project(d.pose.R_CT * Vec3(x, y, 0) + d.pose.t_CT);
    return u.value_or(Vec2(std::numeric_limits<double>::quiet_NaN(), 0));
  };
  const double lw = std::max(2.0, img.width / 500.0);
  if (m.has_ring()) {
    for (const double r : {m.ring_outer_m, m.ring_inner_m}) {
      for (int k = 0; k < 96; ++k) {
        const double a0 = 2 * kPi * k / 96, a1 = 2 * kPi * (k + 1) / 96;
        imageio::draw_line(img, px(r * std::cos(a0), r * std::sin(a0)),
                           px(r * std::cos(a1), r * std::sin(a1)), Rgb{255, 200, 0}, lw);
      }
    }
  }
  for (int i = 0; i < 12; ++i) {
    const Vec2& a = m.vertex[static_cast<std::size_t>(i)];
    const Vec2& b = m.vertex[static_cast<std::size_t>((i + 1) % 12)];
    imageio::draw_line(img, px(a.x(), a.y()), px(b.x(), b.y()), Rgb{0, 255, 0}, lw);
  }
  const double L = 0.5 * m.length_m;
  const Vec2 o = px(0, 0);
  imageio::draw_line(img, o, px(L, 0), Rgb{255, 40, 40}, lw + 1);
  imageio::draw_line(img, o, px(0, L), Rgb{60, 120, 255}, lw + 1);
  const auto z = cam.project(d.pose.R_CT * Vec3(0, 0, -L) + d.pose.t_CT);
  if (z) {
    imageio::draw_line(img, o, *z, Rgb{255, 255, 255}, lw);
  }
  imageio::draw_dot(img, o, lw + 1, Rgb{255, 0, 255});
  imageio::draw_text(img, 8, 8, caption, Rgb{255, 255, 255}, std::max(1, img.width / 640));
}

int run_detect(const DetectOptions& o) {
  const CameraFile cam = load_camera_file(o.camera);
  const TargetFile tf = load_target_file(o.target);
  if (!tf.is_h_marker()) {
    throw ConfigError(o.target + ": not an h-marker target (deckhand detect finds H markers)");
  }
  const auto& target = std::get<HMarkerTarget>(tf.target);
  hmarker::HMarkerSettings settings;
  if (!o.config.empty()) {
    TomlDocument doc = TomlDocument::load(o.config);
    TableReader root = doc.root();
    if (auto t = root.optional_table("hmarker")) {
      settings = hmarker::read_hmarker_settings(*t);
    }
  }
  if (!o.overlay_dir.empty()) {
    check_output_dir("--overlay", o.overlay_dir);
    std::filesystem::create_directories(o.overlay_dir);
  }
  hmarker::HMarkerEstimator est(cam, target, settings);
  const hmarker::HModel file_model = hmarker::HModel::from_target(target);
  int found = 0, errors = 0, n = 0, fitted = 0, dropped = 0;
  std::uint64_t frame = 0;
  for (const std::string& path : o.images) {
    ++n;
    imageio::GreyImage g;
    try {
      g = imageio::read_grey(path);
    } catch (const std::exception& e) {
      std::printf("%s: error: %s\n", path.c_str(), e.what());
      ++errors;
      continue;
    }
    if (g.width != cam.model.width() || g.height != cam.model.height()) {
      std::printf("%s: error: %dx%d pixels, the camera file %s says %dx%d\n", path.c_str(), g.width,
                  g.height, o.camera.c_str(), cam.model.width(), cam.model.height());
      ++errors;
      continue;
    }
    est.reset();  // photographs stand alone
    const VisionMeasurement m = est.process(g.view(), frame++, 0);
    const hmarker::Detection& d = est.last_detection();
    std::string line = path + ": ";
    std::string caption;
    if (m.ok() && d.found) {
      ++found;
      fitted += d.shape_fitted;
      dropped += d.ring_dropped;
      const Pose& T = m.target_from_body;
      const EulerZyx e = euler_from_rotation(T.R);
      auto sd = [&](int i) { return std::sqrt(std::max(0.0, m.covariance(i, i))); };
      const auto c = cam.model.project(d.pose.t_CT);
      const double h_px = cam.model.intrinsics().fx * target.length_m / d.pose.t_CT.z();
      char b[512];
      std::snprintf(b, sizeof b,
                    "found  x %.3f y %.3f z %.3f m  roll %.2f pitch %.2f yaw %.2f deg  "
                    "sigma %.3f %.3f %.3f m %.2f %.2f %.2f deg  H %.0f px at (%.1f, %.1f)  via %s",
                    T.p.x(), T.p.y(), T.p.z(), rad_to_deg(e.roll_rad), rad_to_deg(e.pitch_rad),
                    rad_to_deg(e.yaw_rad), sd(0), sd(1), sd(2), rad_to_deg(sd(3)),
                    rad_to_deg(sd(4)), rad_to_deg(sd(5)), h_px, c ? c->x() : 0.0, c ? c->y() : 0.0,
                    hmarker::to_string(d.path));
      line += b;
      if (file_model.has_ring()) {
        line += d.ring_dropped ? "  ring dropped (not seen where the file puts it)" : "  ring used";
      }
      bool measured = false;
      for (const double pe : d.proportion_error) {
        measured = measured || (std::isfinite(pe) && pe != 0);
      }
      if (measured) {
        line += std::string(d.shape_fitted ? "  proportions (fitted, used)"
                                           : "  proportions (measured)") +
                " vs file: width " + pct(d.proportion_error[0]) + " stroke " +
                pct(d.proportion_error[1]) + " crossbar " + pct(d.proportion_error[2]);
        if (file_model.has_ring() && !d.ring_dropped) {
          line += " ring radius " + pct(d.proportion_error[3]) + " ring width " +
                  pct(d.proportion_error[4]);
        }
      }
      char cap[160];
      std::snprintf(cap, sizeof cap, "H found: x %.2f y %.2f z %.2f m yaw %.1f deg", T.p.x(),
                    T.p.y(), T.p.z(), rad_to_deg(e.yaw_rad));
      caption = cap;
    } else if (d.found) {
      // Seen, and refused by the estimator's integrity checks (docs/hmarker-integrity.md).
      const bool failed_check = (m.flags & kFlagCrossCheckFailed) != 0;
      char why[200];
      if (failed_check) {
        std::snprintf(why, sizeof why,
                      "not found (H seen, refused: its edge and vertex poses disagree beyond 4 "
                      "sigma)");
      } else {
        std::snprintf(
            why, sizeof why,
            "not found (H seen, refused: sigma lateral %.1f cm, tilt %.2f deg: too "
            "uncertain to land on)",
            100 * std::sqrt(std::max(0.0, m.covariance(0, 0) + m.covariance(1, 1))),
            rad_to_deg(std::sqrt(std::max({0.0, m.covariance(3, 3), m.covariance(4, 4)}))));
      }
      line += why;
      caption = failed_check ? "H seen, refused (cross-check)" : "H seen, refused (sigma)";
    } else {
      line += std::string("not found (") + reject_words(d.reject) + ")";
      caption = std::string("no H: ") + reject_words(d.reject);
    }
    std::printf("%s\n", line.c_str());
    if (!o.overlay_dir.empty()) {
      imageio::RgbImage img = imageio::to_rgb(g);
      if (d.found) {
        draw_detection(img, cam.model, file_model, d, caption);
      } else {
        imageio::draw_text(img, 8, 8, caption, {255, 120, 120}, std::max(1, img.width / 640));
      }
      const std::string out = (std::filesystem::path(o.overlay_dir) /
                               (std::filesystem::path(path).stem().string() + ".png"))
                                  .string();
      write_file_atomically(out, imageio::encode_png(img));
    }
  }
  std::printf(
      "detect: H found in %d of %d images (%d with fitted proportions, %d with the ring "
      "dropped), %d unreadable%s%s\n",
      found, n, fitted, dropped, errors, o.overlay_dir.empty() ? "" : "; overlays in ",
      o.overlay_dir.c_str());
  return errors > 0 ? kExitBadInput : kExitOk;
}

const CommandRegistration detect_registration{
    335, "detect",
    [](CLI::App& app) -> CommandMain {
      auto o = std::make_shared<DetectOptions>();
      auto* sub = app.add_subcommand(
          "detect",
          "Find the H marker on photographs (JPEG, PNG, PGM): one line per image with the pose, "
          "its sigma and the fitted proportions, or why not; --overlay draws it");
      sub->add_option("images", o->images, "Image files (each on its own, no tracking)")
          ->required();
      sub->add_option("--camera", o->camera, "Camera file (config/cameras/*.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("--target", o->target, "H-marker target file (config/targets/*.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("--overlay", o->overlay_dir,
                      "Directory for DIR/<image>.png with the outline, ring, axes and pose drawn");
      sub->add_option("-c,--config", o->config, "Daemon config: its [hmarker] table")
          ->check(CLI::ExistingFile);
      sub->footer(
          "The image size must be the camera file's. See docs/hmarker.md, section 'The first "
          "hour'. deckhand target measure writes a target file from one photo of your marker.");
      return [o] { return run_detect(*o); };
    },
    "deckhand detect photo.jpg --camera config/cameras/uncalibrated-1280x800.toml --target "
    "config/targets/h1.toml --overlay overlays/"};

}  // namespace
}  // namespace deckhand::cli
