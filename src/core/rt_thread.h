#pragma once
// Real-time thread launcher and process set-up.
//
// Every pipeline thread is started from a ThreadSpec (name, SCHED_FIFO priority, CPU, stack
// size) that comes from config. When the process lacks the permission for SCHED_FIFO
// (CAP_SYS_NICE / RLIMIT_RTPRIO, or a CONFIG_RT_GROUP_SCHED kernel that gives systemd services
// no RT budget) or for mlockall (CAP_IPC_LOCK / RLIMIT_MEMLOCK), the thread still runs, with
// normal scheduling, and exactly one warning names what is missing. realtime_report() tells the
// flight modes, which refuse to arm in that state unless configured for bench use.
//
// Thread-safe (all functions).
#include <cstddef>
#include <functional>
#include <string>

namespace deckhand {

struct ThreadSpec {
  std::string name;                        // ≤ 15 characters (pthread_setname_np)
  int priority = 0;                        // 1..99 → SCHED_FIFO; 0 → SCHED_OTHER
  int cpu = -1;                            // pin to this CPU; -1 → any
  std::size_t stack_bytes = 256 * 1024;    // explicit: mlockall would otherwise lock 8 MiB each
  std::size_t prefault_bytes = 64 * 1024;  // stack touched at start so no page fault comes later
};

struct RealtimeReport {
  bool memory_locked = false;
  bool all_threads_realtime = true;  // every thread that asked for SCHED_FIFO got it
  bool all_threads_pinned = true;
  int threads_started = 0;
  std::string missing;  // human-readable: what permission is missing, empty if none
};

// mlockall(MCL_CURRENT | MCL_FUTURE). Returns false (and warns once) when not permitted.
bool lock_process_memory();
RealtimeReport realtime_report();
// For tests: forget the warnings so the "one warning" behaviour can be checked again.
void reset_realtime_report_for_tests();
// Where the single warning goes; default stderr. Tests capture it.
void set_realtime_warning_sink(std::function<void(const std::string&)> sink);

// An owned, joinable thread. Not copyable; movable. join() on destruction.
class RtThread {
 public:
  RtThread() = default;
  RtThread(const ThreadSpec& spec, std::function<void()> body);
  RtThread(RtThread&& other) noexcept;
  RtThread& operator=(RtThread&& other) noexcept;
  RtThread(const RtThread&) = delete;
  RtThread& operator=(const RtThread&) = delete;
  ~RtThread();

  bool joinable() const noexcept { return started_; }
  void join();
  // What the thread actually got (valid once it has started running; see wait_started()).
  bool got_realtime() const noexcept;
  bool got_affinity() const noexcept;
  void wait_started() const;

  struct State;  // implementation detail, defined in rt_thread.cpp

 private:
  State* state_ = nullptr;
  bool started_ = false;
};

}  // namespace deckhand
