// deckhand: one binary, subcommands. See cli/command_registry.h for how commands plug in.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "cli/build_info.h"
#include "cli/command_registry.h"
#include "config/toml_reader.h"

int main(int argc, char** argv) {
  using namespace deckhand::cli;
  CLI::App app{
      "deckhand - vision landing daemon for quadrotors.\n"
      "Measures the vehicle's 6-DoF pose over a moire target (MT-1) or an \"H\" helipad marker "
      "(H-1), fuses it with an IMU, closes the position and yaw loops and drives the aircraft "
      "through the transmitter's trainer port.",
      "deckhand"};
  app.require_subcommand(1);
  app.set_version_flag("-V,--version", "deckhand " DECKHAND_VERSION " (" DECKHAND_GIT_DESCRIBE ")");

  auto& registry = command_registry();
  std::stable_sort(registry.begin(), registry.end(),
                   [](const CommandEntry& a, const CommandEntry& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, CommandMain>> commands;
  for (auto& entry : registry) {
    const std::size_t before = app.get_subcommands({}).size();
    CommandMain run = entry.setup(app);
    const auto subs = app.get_subcommands({});
    if (subs.size() != before + 1) {
      std::fprintf(stderr, "deckhand: internal error: command '%s' did not add a subcommand\n",
                   entry.name.c_str());
      return kExitFailure;
    }
    commands.emplace_back(subs.back(), std::move(run));
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }

  for (auto& [sub, run] : commands) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const deckhand::ConfigError& e) {
        std::fprintf(stderr, "deckhand %s: %s\n", sub->get_name().c_str(), e.what());
        return kExitBadInput;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "deckhand %s: %s\n", sub->get_name().c_str(), e.what());
        return kExitFailure;
      }
    }
  }
  return kExitBadInput;
}
