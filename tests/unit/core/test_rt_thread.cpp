#include <gtest/gtest.h>
#include <linux/capability.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <vector>

#include "core/rt_thread.h"

namespace deckhand {
namespace {

// Drops CAP_SYS_NICE and sets RLIMIT_RTPRIO to 0, so SCHED_FIFO is refused even for root.
bool drop_realtime_permission() {
  __user_cap_header_struct hdr{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &hdr, data) != 0) {
    return false;
  }
  data[0].effective &= ~(1u << CAP_SYS_NICE);
  data[0].permitted &= ~(1u << CAP_SYS_NICE);
  if (syscall(SYS_capset, &hdr, data) != 0) {
    return false;
  }
  rlimit lim{0, 0};
  return setrlimit(RLIMIT_RTPRIO, &lim) == 0;
}

TEST(RtThread, RunsBodyWithNameAndReportsWhatItGot) {
  std::atomic<bool> ran{false};
  ThreadSpec spec;
  spec.name = "dh-test";
  spec.stack_bytes = 128 * 1024;
  spec.prefault_bytes = 32 * 1024;
  RtThread t(spec, [&] {
    char name[16] = {};
    pthread_getname_np(pthread_self(), name, sizeof name);
    ran = std::string(name) == "dh-test";
  });
  t.wait_started();
  t.join();
  EXPECT_TRUE(ran.load());
  EXPECT_FALSE(t.got_realtime());  // priority 0 was asked for
}

TEST(RtThread, PinsToRequestedCpu) {
  std::atomic<int> cpu_seen{-1};
  ThreadSpec spec;
  spec.name = "dh-pin";
  spec.cpu = 0;
  RtThread t(spec, [&] { cpu_seen = sched_getcpu(); });
  t.join();
  EXPECT_EQ(cpu_seen.load(), 0);
}

// In a child process without the permission: threads still run, with normal scheduling, and
// exactly one warning names the missing permission however many threads are started.
TEST(RtThread, WithoutPermissionRunsNormallyWithOneWarning) {
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(pipefd[0]);
    if (!drop_realtime_permission()) {
      _exit(3);
    }
    reset_realtime_report_for_tests();
    std::vector<std::string> warnings;
    set_realtime_warning_sink([&](const std::string& w) { warnings.push_back(w); });
    std::atomic<int> ran{0};
    for (int i = 0; i < 3; ++i) {
      ThreadSpec spec;
      spec.name = "dh-rt" + std::to_string(i);
      spec.priority = 50;
      RtThread t(spec, [&] {
        int policy;
        sched_param p;
        pthread_getschedparam(pthread_self(), &policy, &p);
        if (policy == SCHED_OTHER) {
          ran.fetch_add(1);
        }
      });
      t.join();
    }
    const RealtimeReport r = realtime_report();
    const bool ok = ran.load() == 3 && warnings.size() == 1 && !r.all_threads_realtime &&
                    warnings[0].find("CAP_SYS_NICE") != std::string::npos &&
                    warnings[0].find("RLIMIT_RTPRIO") != std::string::npos;
    const char c = ok ? 'y' : 'n';
    (void)!write(pipefd[1], &c, 1);
    _exit(0);
  }
  close(pipefd[1]);
  char c = '?';
  ASSERT_EQ(read(pipefd[0], &c, 1), 1);
  int status = 0;
  waitpid(pid, &status, 0);
  close(pipefd[0]);
  EXPECT_EQ(c, 'y');
}

TEST(RtThread, GrantedWhenPermitted) {
  // Meaningful only where SCHED_FIFO is allowed (root with CAP_SYS_NICE, or RLIMIT_RTPRIO).
  rlimit lim{};
  getrlimit(RLIMIT_RTPRIO, &lim);
  sched_param probe{1};
  const bool permitted = sched_setscheduler(0, SCHED_FIFO, &probe) == 0;
  if (permitted) {
    sched_param normal{0};
    sched_setscheduler(0, SCHED_OTHER, &normal);
  }
  std::atomic<int> policy_seen{-1};
  ThreadSpec spec;
  spec.name = "dh-fifo";
  spec.priority = 10;
  set_realtime_warning_sink([](const std::string&) {});
  RtThread t(spec, [&] {
    int policy;
    sched_param p;
    pthread_getschedparam(pthread_self(), &policy, &p);
    policy_seen = policy;
  });
  t.join();
  EXPECT_EQ(policy_seen.load() == SCHED_FIFO, permitted);
  EXPECT_EQ(t.got_realtime(), permitted);
}

TEST(RtThread, MemoryLockReportsOutcome) {
  set_realtime_warning_sink([](const std::string&) {});
  const bool locked = lock_process_memory();
  EXPECT_EQ(realtime_report().memory_locked, locked);
  munlockall();
}

}  // namespace
}  // namespace deckhand
