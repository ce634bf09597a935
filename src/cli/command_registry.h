#pragma once
// Subcommand registration. Each cmd_<name>.cpp defines one static CommandRegistration; main()
// builds the CLI11 app from all of them, sorted by `order` (the order --help lists them in).
//
// A command's setup function adds its CLI11 subcommand and options and returns the function to
// run when it is selected; that function returns the process exit status.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace deckhand::cli {

using CommandMain = std::function<int()>;
using CommandSetup = std::function<CommandMain(CLI::App& app)>;

struct CommandEntry {
  int order;
  std::string name;
  CommandSetup setup;
};

std::vector<CommandEntry>& command_registry();

struct CommandRegistration {
  CommandRegistration(int order, std::string name, CommandSetup setup) {
    command_registry().push_back({order, std::move(name), std::move(setup)});
  }
};

// Exit statuses shared by all commands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the job ran and failed (a check failed, …)
inline constexpr int kExitBadInput = 2;  // bad command line, config or input file

}  // namespace deckhand::cli
