// deckhand replay DUMP --camera CAMERA.toml --target TARGET.toml --out POSES.csv
//                [--size WxH] [--pixel-format GREY|YUYV|RGB24] [--fps F] [--config DAEMON.toml]
//                [--timings]
// SPEC §5–§7. Exit 0 on success; 2 with a one-line reason on bad input (a fault in the dump or
// a sidecar still writes every frame before it); 1 when the output cannot be written.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/command_registry.h"
#include "replay/replay_runner.h"

namespace deckhand::cli {
namespace {

struct ReplayCli {
  replay::ReplayOptions o;
  std::string size;
  std::string pixel_format;
  double fps = 0;
  std::string config;
};

int run_replay_command(ReplayCli& c) {
  if (!c.size.empty()) {
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(c.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 ||
        w > 16384 || h > 16384) {
      std::fprintf(stderr, "deckhand replay: --size '%s': expected WxH, e.g. 640x480\n",
                   c.size.c_str());
      return kExitBadInput;
    }
    c.o.size = std::make_pair(w, h);
  }
  if (!c.pixel_format.empty()) {
    const auto f = parse_pixel_format(c.pixel_format);
    if (!f) {
      std::fprintf(stderr, "deckhand replay: --pixel-format '%s': expected GREY, YUYV or RGB24\n",
                   c.pixel_format.c_str());
      return kExitBadInput;
    }
    c.o.pixel_format = *f;
  }
  if (c.fps != 0) {
    c.o.fps = c.fps;
  }
  if (!c.config.empty()) {
    c.o.config_path = c.config;
  }
  replay::ReplaySummary s;
  try {
    s = replay::run_replay(c.o);
  } catch (const std::invalid_argument& e) {  // no estimator for this target / camera
    std::fprintf(stderr, "deckhand replay: %s\n", e.what());
    return kExitBadInput;
  }
  std::fputs(replay::format_summary(s, c.o.out_path).c_str(), stdout);
  if (s.error) {
    std::fprintf(stderr, "deckhand replay: %s\n", s.error->text().c_str());
    return kExitBadInput;
  }
  return kExitOk;
}

const CommandRegistration registration{
    30, "replay", [](CLI::App& app) -> CommandMain {
      auto c = std::make_shared<ReplayCli>();
      auto* sub = app.add_subcommand(
          "replay",
          "Run the pose estimator over a raw frame dump and write poses as CSV (SPEC §5-7)");
      sub->add_option("dump", c->o.dump_path, "Raw frame dump (v4l2-ctl --stream-to format)")
          ->required();
      sub->add_option("--camera", c->o.camera_path, "Camera file (config/cameras/*.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("--target", c->o.target_path, "Target file (config/targets/*.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("--out", c->o.out_path, "Output CSV")->required();
      sub->add_option("--size", c->size, "Frame size WxH (overrides the camera file)");
      sub->add_option("--pixel-format", c->pixel_format,
                      "GREY, YUYV or RGB24 (overrides the camera file)");
      sub->add_option("--fps", c->fps, "Frame rate when there is no DUMP.ts.csv (default 30)")
          ->check(CLI::PositiveNumber);
      sub->add_option("--config", c->config, "Daemon config: estimator settings ([moire] ...)")
          ->check(CLI::ExistingFile);
      sub->add_flag("--timings", c->o.timing_columns,
                    "Append per-stage time columns (t_<stage>_us); these differ run to run");
      return [c] { return run_replay_command(*c); };
    }};

}  // namespace
}  // namespace deckhand::cli
