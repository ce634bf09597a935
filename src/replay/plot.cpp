#include "replay/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

extern char** environ;

namespace deckhand::replay {

namespace {

bool is_file(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string exe_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) {
    return {};
  }
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? std::string{} : p.substr(0, slash);
}

// Reads what the child wrote to the pipe (its stderr), last line first-class.
std::string last_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) {
    text.pop_back();
  }
  const auto nl = text.rfind('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

}  // namespace

std::optional<std::string> find_plot_script(std::string* why) {
  std::vector<std::string> tried;
  if (const char* env = std::getenv("DECKHAND_PLOT_SCRIPT"); env != nullptr && *env != 0) {
    if (is_file(env)) {
      return std::string(env);
    }
    tried.emplace_back(std::string(env) + " ($DECKHAND_PLOT_SCRIPT)");
  } else {
    const std::string dir = exe_dir();
    if (!dir.empty()) {
      tried.push_back(dir + "/plot-poses.py");
      tried.push_back(dir + "/../share/deckhand/plot-poses.py");
    }
    tried.emplace_back(DECKHAND_PLOT_SCRIPT_DEFAULT);
    for (const auto& p : tried) {
      if (is_file(p)) {
        return p;
      }
    }
  }
  if (why != nullptr) {
    *why = "plot script tools/plot-poses.py not found (tried";
    for (const auto& p : tried) {
      *why += " " + p;
    }
    *why += "; set DECKHAND_PLOT_SCRIPT)";
  }
  return std::nullopt;
}

std::optional<std::string> plot_poses(const std::string& poses_csv, const std::string& truth_csv,
                                      const std::string& out_dir) {
  std::string why;
  const auto script = find_plot_script(&why);
  if (!script) {
    return why;
  }
  std::string python = "python3";
  if (const char* env = std::getenv("DECKHAND_PYTHON"); env != nullptr && *env != 0) {
    python = env;
  } else if (is_file("/usr/bin/python3")) {
    python = "/usr/bin/python3";
  }
  std::vector<std::string> args = {python, *script, "--poses", poses_csv, "--out", out_dir};
  if (!truth_csv.empty()) {
    args.insert(args.end(), {"--truth", truth_csv});
  }
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);

  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) {
    return std::string("pipe: ") + std::strerror(errno);
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, pipe_fd[1], STDERR_FILENO);
  posix_spawn_file_actions_adddup2(&fa, pipe_fd[1], STDOUT_FILENO);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, python.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(pipe_fd[1]);
  if (rc != 0) {
    ::close(pipe_fd[0]);
    return "cannot run " + python + ": " + std::strerror(rc) +
           " (install python3 and python3-matplotlib, or set DECKHAND_PYTHON)";
  }
  std::string output;
  char buf[1024];
  for (;;) {
    const ssize_t n = ::read(pipe_fd[0], buf, sizeof buf);
    if (n > 0) {
      output.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    return std::nullopt;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    return "cannot run " + python + " (install python3 and python3-matplotlib, or set " +
           "DECKHAND_PYTHON)";
  }
  std::string msg = last_line(output);
  if (msg.empty()) {
    msg = WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : "killed by a signal";
  }
  return *script + ": " + msg;
}

}  // namespace deckhand::replay
