// deckhand target artwork --target FILE [--out-dir DIR] [--scale S]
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
      return [o] { return run_artwork(*o); };
    },
    "deckhand target artwork --target config/targets/mt1.toml --out-dir art/"};

}  // namespace
}  // namespace deckhand::cli
