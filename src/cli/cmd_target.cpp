// deckhand target artwork --target FILE [--out-dir DIR] [--scale S]
// deckhand target measure PHOTO --camera CAM --length-m L --out TARGET.toml
//
// Printable SVG (millimetres) for building a reference target: MT-1's two ruling
// transparencies and its drilling/assembly drawing, or the H marker at any scale.
// docs/building-a-target.md is the how-to.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "artwork/artwork.h"
#include "artwork/nested_artwork.h"
#include "cli/atomic_file.h"
#include "cli/command_registry.h"
#include "cli/option_checks.h"
#include "config/toml_reader.h"
#include "geometry/camera_file.h"
#include "imageio/image_file.h"
#include "vision/hmarker/target_measure.h"

namespace deckhand::cli {
namespace {

struct ArtworkOptions {
  std::string target, out_dir = ".";
  double scale = 1.0;
};

int run_artwork(const ArtworkOptions& o) {
  const TargetFile t = load_target_file(o.target);
  check_output_dir("--out-dir", o.out_dir);
  std::filesystem::create_directories(o.out_dir);
  const std::string stem = std::filesystem::path(o.target).stem().string();
  std::vector<std::pair<std::string, std::string>> files;
  if (t.is_nested()) {
    try {
      files = artwork::nested_sheets(t, stem, o.scale);  // SPEC §8, §9 (issue 20)
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  } else if (const auto* m = std::get_if<MoireTarget>(&t.target)) {
    if (o.scale != 1.0) {
      throw ConfigError(
          "--scale: the moire rulings are printed at 1:1 only (lambda and d are "
          "what the estimator measures with)");
    }
    files.emplace_back(stem + "-top-ruling.svg",
                       artwork::mt1_ruling_svg(*m, artwork::RulingLayer::kTop));
    files.emplace_back(stem + "-bottom-ruling.svg",
                       artwork::mt1_ruling_svg(*m, artwork::RulingLayer::kBottom));
    files.emplace_back(stem + "-assembly.svg", artwork::mt1_assembly_svg(*m));
  } else {
    const auto& h = std::get<HMarkerTarget>(t.target);
    char scale[32];
    std::snprintf(scale, sizeof scale, "%g", o.scale);
    files.emplace_back(stem + "-marker-x" + scale + ".svg", artwork::h_marker_svg(h, o.scale));
  }
  for (const auto& [name, text] : files) {
    const auto path = std::filesystem::path(o.out_dir) / name;
    write_file_atomically(path.string(), text);
    std::printf("wrote %s\n", path.string().c_str());
  }
  return kExitOk;
}

// --- target measure (issue 19): the user's own H marker from one near-nadir photo ----------
struct MeasureOptions {
  std::string photo, camera, out;
  double length_m = 0;
};

// The output's folder must exist and be writable before the photo is measured.
void check_measure_output(const std::string& out) {
  const std::filesystem::path p(out);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw ConfigError("--out " + out + ": the folder " + dir.string() + " does not exist");
  }
  if (std::filesystem::is_directory(p, ec)) {
    throw ConfigError("--out " + out + ": is a directory, give a file name (TARGET.toml)");
  }
}

int run_measure(const MeasureOptions& o) {
  check_output_file("--out", o.out);  // before the fit, not after it
  if (!(o.length_m > 0) || !std::isfinite(o.length_m) || o.length_m > 100) {
    throw ConfigError("--length-m: the H's length in metres, more than 0 and at most 100");
  }
  check_measure_output(o.out);
  const CameraFile cam = load_camera_file(o.camera);
  const imageio::GreyImage g = imageio::read_grey(o.photo);
  if (g.width != cam.model.width() || g.height != cam.model.height()) {
    throw ConfigError(o.photo + ": " + std::to_string(g.width) + "x" + std::to_string(g.height) +
                      " pixels, the camera file " + o.camera + " says " +
                      std::to_string(cam.model.width()) + "x" + std::to_string(cam.model.height()));
  }
  const hmarker::MeasuredTarget m = hmarker::measure_target(g.view(), cam.model, o.length_m);
  if (!m.ok) {
    std::fprintf(stderr, "deckhand target measure: %s: %s; nothing written\n", o.photo.c_str(),
                 m.why.c_str());
    return kExitFailure;
  }
  write_file_atomically(o.out, hmarker::measured_target_text(m, o.photo, o.camera));
  const HMarkerTarget& t = m.target;
  std::printf(
      "target measure: H %.0f px, tilt %.1f deg; width %.4f m, stroke %.4f m, crossbar %.4f m, "
      "%s, %s\n",
      m.h_px, m.tilt_deg, t.width_m, t.stroke_m, t.crossbar_height_m,
      m.ring ? ("ring " + std::to_string(t.ring_outer_radius_m).substr(0, 6) + " m wide " +
                std::to_string(t.ring_width_m).substr(0, 6) + " m")
                   .c_str()
             : "no ring",
      t.polarity == MarkerPolarity::kLightOnDark ? "light-on-dark" : "dark-on-light");
  std::printf(
      "fit residual: corners %.2f px RMS, edges %.2f px (%d of %d samples on the outline)\n",
      m.corner_rms_px, m.edge_sigma_px, m.edge_inliers, m.edge_samples);
  std::printf("wrote %s\n", o.out.c_str());
  return kExitOk;
}

const CommandRegistration target_registration{
    410, "target",
    [](CLI::App& app) -> CommandMain {
      auto* sub = app.add_subcommand("target", "Reference targets: printable artwork");
      sub->require_subcommand(1);
      auto o = std::make_shared<ArtworkOptions>();
      auto* art = sub->add_subcommand(
          "artwork",
          "Write printable SVG (millimetres) for a target file: MT-1's top and bottom ruling "
          "transparencies (1:1) and drilling/assembly drawing, or the H marker at --scale");
      art->add_option("--target", o->target, "Target file (config/targets/mt1.toml, h1.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      art->add_option("--out-dir", o->out_dir, "Directory for the SVG files (created when missing)")
          ->capture_default_str();
      art->add_option("--scale", o->scale,
                      "H marker only: size factor (1 = the file's dimensions; H-1 is the helipad "
                      "marking at 1:10, so 10 gives a full-size helipad)")
          ->capture_default_str();
      art->footer(
          "Print at 100 % (no 'fit to page'); each sheet has a 100 mm scale bar to check. The "
          "page is seen from above with the target's front edge (+x) up. See "
          "docs/building-a-target.md.");
      auto mo = std::make_shared<MeasureOptions>();
      auto* meas = sub->add_subcommand(
          "measure",
          "Write a target file for your own H marker from one near-nadir photo: the H's width, "
          "stroke, crossbar, ring and polarity fitted on the photo, the length given");
      meas->add_option("photo", mo->photo, "Photo (JPEG, PNG, PGM) with the whole H in view")
          ->required()
          ->check(CLI::ExistingFile);
      meas->add_option("--camera", mo->camera, "Camera file of the photo (config/cameras/*.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      meas->add_option("--length-m", mo->length_m,
                       "The H's length (outer ends of the uprights), metres, measured by tape")
          ->required()
          ->check(number_range(1e-3, 100));
      meas->add_option("-o,--out", mo->out, "Target file to write (TARGET.toml)")->required();
      meas->footer(
          "Then: deckhand detect PHOTOS --camera CAM --target TARGET.toml. See docs/hmarker.md, "
          "section 'The first hour'.");
      CommandMain artwork_main = [o] { return run_artwork(*o); };
      return [art, meas, artwork_main, mo]() -> int {
        if (meas->parsed()) {
          return run_measure(*mo);
        }
        (void)art;
        return artwork_main();
      };
    },
    "deckhand target artwork --target config/targets/mt1.toml --out-dir art/"};

}  // namespace
}  // namespace deckhand::cli
