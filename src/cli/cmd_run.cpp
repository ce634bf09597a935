// deckhand run --config FILE [--check-config]
#include <cstdio>
#include <memory>
#include <string>

#include "cli/command_registry.h"
#include "config/daemon_config.h"

namespace deckhand::cli {
namespace {

struct RunOptions {
  std::string config_path = "/etc/deckhand/deckhand.toml";
  bool check_only = false;
};

void print_config(const DaemonConfig& c) {
  std::printf("config %s: ok\n", c.source.c_str());
  std::printf("  realtime  lock_memory=%s bench_mode=%s\n", c.realtime.lock_memory ? "yes" : "no",
              c.realtime.bench_mode ? "yes" : "no");
  std::printf("  %-10s %8s %5s %10s\n", "thread", "priority", "cpu", "stack_kib");
  for (ThreadRole r : kAllThreadRoles) {
    const ThreadSpec& s = c.thread(r);
    std::printf("  %-10s %8d %5d %10zu\n", thread_role_name(r), s.priority, s.cpu,
                s.stack_bytes / 1024);
  }
}

int run_daemon(const RunOptions& o) {
  const DaemonConfig config = load_daemon_config(o.config_path);
  if (o.check_only) {
    print_config(config);
    return kExitOk;
  }
  std::fprintf(stderr,
               "deckhand run: %s is valid, but this build has no flight pipeline yet "
               "(camera, IMU and PPM wiring land with the daemon issue); use --check-config\n",
               o.config_path.c_str());
  return kExitFailure;
}

const CommandRegistration registration{
    100, "run", [](CLI::App& app) -> CommandMain {
      auto o = std::make_shared<RunOptions>();
      auto* sub = app.add_subcommand("run", "Run the flight daemon (systemd service entry point)");
      sub->add_option("-c,--config", o->config_path, "Daemon config file")
          ->capture_default_str()
          ->check(CLI::ExistingFile);
      sub->add_flag("--check-config", o->check_only,
                    "Validate the config (unknown keys and out-of-range values are errors), "
                    "print the effective settings and exit");
      return [o] { return run_daemon(*o); };
    }};

}  // namespace
}  // namespace deckhand::cli
