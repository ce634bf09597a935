// `deckhand run --dry-run` as systemd starts it: the test is the service manager. It listens on
// the $NOTIFY_SOCKET datagram socket and checks READY=1 after start-up, WATCHDOG=1 pings while
// the threads beat, STOPPING=1, and exit status 0 — once by --duration, once by SIGTERM (PPM
// failsafe first, then the report).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/integration/daemon/daemon_fixture.h"
#include "tests/support/files.h"
#include "tests/unit/tof/deck_dump.h"

extern char** environ;

namespace deckhand {
namespace {

const std::string kDir = std::string(DECKHAND_BINARY_DIR) + "/daemon_cli_fixture";

struct DaemonRun {
  std::vector<std::string> messages;  // datagrams in arrival order
  int status = -1;
  std::string out;
};

using deckhand::test::slurp;

// Starts deckhand with `args`, collects notifications until it exits; with `term_after_ready`
// sends SIGTERM once READY=1 arrived.
DaemonRun run_daemon(const std::vector<std::string>& args, bool term_after_ready) {
  const char* exe = std::getenv("DECKHAND_EXE");
  EXPECT_NE(exe, nullptr) << "DECKHAND_EXE not set (run through ctest)";
  DaemonRun run;
  if (exe == nullptr) {
    return run;
  }
  const int sock = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  EXPECT_GE(sock, 0);
  const std::string name =
      "deckhand-test-notify-" + std::to_string(::getpid()) + (term_after_ready ? "-term" : "-dur");
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path + 1, name.data(), name.size());  // abstract namespace
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size());
  EXPECT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), len), 0) << std::strerror(errno);

  std::vector<std::string> argv_s;
  const char* emu = std::getenv("DECKHAND_EMULATOR");
  if (emu != nullptr && *emu != '\0') {
    argv_s.emplace_back(emu);
  }
  argv_s.emplace_back(exe);
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_s) {
    argv.push_back(s.data());
  }
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "NOTIFY_SOCKET=", 14) != 0 && std::strncmp(*e, "WATCHDOG_", 9) != 0) {
      env_s.emplace_back(*e);
    }
  }
  env_s.push_back("NOTIFY_SOCKET=@" + name);
  env_s.push_back("WATCHDOG_USEC=400000");
  std::vector<char*> envp;
  for (std::string& s : env_s) {
    envp.push_back(s.data());
  }
  envp.push_back(nullptr);
  const std::string out_path = kDir + (term_after_ready ? "/term.out" : "/duration.out");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  // posix_spawnp: the emulator (qemu-*-static, cross flavours) is found on PATH.
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0) << std::strerror(rc);
  if (rc != 0) {
    ::close(sock);
    return run;
  }
  bool sent_term = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  for (;;) {
    pollfd p{sock, POLLIN, 0};
    if (::poll(&p, 1, 50) > 0) {
      char buf[512];
      const ssize_t n = ::recv(sock, buf, sizeof buf, 0);
      if (n > 0) {
        run.messages.emplace_back(buf, static_cast<std::size_t>(n));
        if (term_after_ready && !sent_term && run.messages.back() == "READY=1") {
          ::usleep(600'000);  // let it fly a little first
          ::kill(pid, SIGTERM);
          sent_term = true;
        }
      }
      continue;
    }
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      run.status = status;
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ADD_FAILURE() << "deckhand run did not stop";
      break;
    }
  }
  // Whatever was sent just before the exit.
  char buf[512];
  ssize_t n;
  while ((n = ::recv(sock, buf, sizeof buf, MSG_DONTWAIT)) > 0) {
    run.messages.emplace_back(buf, static_cast<std::size_t>(n));
  }
  ::close(sock);
  run.out = slurp(out_path);
  return run;
}

std::size_t index_of(const std::vector<std::string>& v, const std::string& s) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] == s) {
      return i;
    }
  }
  return v.size();
}

std::vector<std::string> base_args(const std::string& dump, const std::string& ppm) {
  return {"run",      "--config",          test::kDaemonConfig, "--dry-run",         dump,
          "--camera", test::kDaemonCamera, "--target",          test::kDaemonTarget, "--ppm-out",
          ppm};
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& m : v) {
    s += "[" + m + "] ";
  }
  return s;
}

TEST(DaemonCli, DurationRunNotifiesReadyAndWatchdog) {
  const std::string dump = test::hover_dump(kDir, 60);
  std::vector<std::string> args = base_args(dump, kDir + "/duration.ppm.csv");
  args.insert(args.end(), {"--duration", "2"});
  const DaemonRun r = run_daemon(args, false);
  ASSERT_TRUE(WIFEXITED(r.status)) << r.status;
  EXPECT_EQ(WEXITSTATUS(r.status), 0) << r.out;
  const std::size_t ready = index_of(r.messages, "READY=1");
  const std::size_t watchdog = index_of(r.messages, "WATCHDOG=1");
  ASSERT_LT(ready, r.messages.size()) << joined(r.messages);
  ASSERT_LT(watchdog, r.messages.size()) << joined(r.messages);
  EXPECT_LT(ready, watchdog) << "a watchdog ping before READY: " << joined(r.messages);
  EXPECT_LT(index_of(r.messages, "STOPPING=1"), r.messages.size()) << joined(r.messages);
  EXPECT_NE(r.out.find("stopped (duration reached); PPM failsafe sent"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("rt_allocations=0"), std::string::npos) << r.out;
  EXPECT_FALSE(test::ppm_frames(kDir + "/duration.ppm.csv").empty());
}

TEST(DaemonCli, SigtermPutsPpmToFailsafeThenExitsZero) {
  const std::string dump = test::hover_dump(kDir, 60);
  const DaemonRun r = run_daemon(base_args(dump, kDir + "/term.ppm.csv"), true);
  ASSERT_TRUE(WIFEXITED(r.status)) << r.status;
  EXPECT_EQ(WEXITSTATUS(r.status), 0) << r.out;
  EXPECT_LT(index_of(r.messages, "READY=1"), r.messages.size()) << joined(r.messages);
  EXPECT_NE(r.out.find("stopped (SIGTERM); PPM failsafe sent"), std::string::npos) << r.out;
}

// [depth] enabled in a dry run: DUMP.depth (as `deckhand render --depth-camera` writes it)
// plays on the dump's clock into dh-depth, and the shutdown report counts its planes; without
// DUMP.depth the daemon refuses to start and says which file it wanted.
TEST(DaemonCli, DepthSectionPlaysTheDepthDumpBesideTheMainOne) {
  const std::string dump = tof::test::deck_dump(kDir + "/deck", "hover.raw", 45, 1.2, 1.2, true);
  const std::string config = kDir + "/depth.toml";
  {
    std::ofstream out(config);
    // Under a sanitizer an H frame costs ~0.2 s, more than the shipped fusion window: without
    // a wider one no pose would reach the filter and no plane could be accepted.
    std::string shipped = slurp(test::kDaemonConfig);
    const std::string window = "history_s = 0.25 ";
    const std::size_t at = shipped.find(window);
    ASSERT_NE(at, std::string::npos) << test::kDaemonConfig;
    shipped.replace(at, window.size(), "history_s = 1.0  ");
    out << shipped << "\n[depth]\nenabled = true\nmodel = \"" << tof::test::kPmd
        << "\"\nfps = 30.0\n";
  }
  std::vector<std::string> args = {"run",
                                   "--config",
                                   config,
                                   "--dry-run",
                                   dump,
                                   "--camera",
                                   tof::test::kPelican,
                                   "--target",
                                   tof::test::kH1,
                                   "--ppm-out",
                                   kDir + "/depth.ppm.csv",
                                   "--duration",
                                   "3"};
  const DaemonRun r = run_daemon(args, false);
  ASSERT_TRUE(WIFEXITED(r.status)) << r.status;
  EXPECT_EQ(WEXITSTATUS(r.status), 0) << r.out;
  const std::size_t at = r.out.find("depth: frames=");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(std::stoi(r.out.substr(at + 14)), 30) << r.out;
  const std::size_t planes = r.out.find("planes=", at);
  ASSERT_NE(planes, std::string::npos) << r.out;
  EXPECT_GT(std::stoi(r.out.substr(planes + 7)), 30) << r.out;
  EXPECT_NE(r.out.find("deck_accepted="), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("deck_accepted=0 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dh-depth"), std::string::npos) << r.out;

  // The same config over a dump that has no depth frames beside it.
  const std::string bare = kDir + "/deck/nodepth.raw";
  std::filesystem::copy_file(dump, bare, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(dump + ".ts.csv", bare + ".ts.csv",
                             std::filesystem::copy_options::overwrite_existing);
  args[4] = bare;
  const DaemonRun no = run_daemon(args, false);
  ASSERT_TRUE(WIFEXITED(no.status)) << no.status;
  EXPECT_NE(WEXITSTATUS(no.status), 0) << no.out;
  EXPECT_EQ(index_of(no.messages, "READY=1"), no.messages.size()) << joined(no.messages);
}

// --record while the dump plays to its end: the recording holds the same frame bytes in the same
// order (a dry run has no drops at 30 fps), a .ts.csv row per frame, the IMU samples the
// estimator saw, and the config used.
TEST(DaemonCli, RecordWritesTheFramesItFlew) {
  const std::string dump = test::hover_dump(kDir + "/rec_src", 30);
  const std::string rec = kDir + "/rec";
  std::vector<std::string> args = base_args(dump, kDir + "/rec.ppm.csv");
  args.insert(args.end(), {"--record", rec});
  const DaemonRun r = run_daemon(args, false);
  ASSERT_TRUE(WIFEXITED(r.status)) << r.status;
  ASSERT_EQ(WEXITSTATUS(r.status), 0) << r.out;
  EXPECT_NE(r.out.find("frames_written=30 frames_dropped=0"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(rec + "/flight.raw"), slurp(dump)) << "recorded frames differ from the dump";
  const std::string ts = slurp(rec + "/flight.raw.ts.csv");
  EXPECT_EQ(std::count(ts.begin(), ts.end(), '\n'), 31) << ts.substr(0, 200);
  const std::string imu = slurp(rec + "/flight.raw.imu.csv");
  EXPECT_GT(std::count(imu.begin(), imu.end(), '\n'), 100) << "about 1 s at the IMU rate";
  EXPECT_EQ(slurp(rec + "/flight.raw.config.toml"), slurp(test::kDaemonConfig));
}

}  // namespace
}  // namespace deckhand
