#include "core/rt_thread.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <utility>

namespace deckhand {

namespace {

struct ReportState {
  std::mutex mutex;
  RealtimeReport report;
  bool warned_sched = false;
  bool warned_memlock = false;
  std::function<void(const std::string&)> sink;
};

ReportState& report_state() {
  static ReportState s;
  return s;
}

void warn_locked(ReportState& s, const std::string& text) {
  if (!s.report.missing.empty()) {
    s.report.missing += "; ";
  }
  s.report.missing += text;
  const std::string line = "deckhand: warning: " + text;
  if (s.sink) {
    s.sink(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

void note_sched_failure(int err, const std::string& thread) {
  auto& s = report_state();
  std::lock_guard lock(s.mutex);
  s.report.all_threads_realtime = false;
  if (!s.warned_sched) {
    s.warned_sched = true;
    warn_locked(s, "SCHED_FIFO not permitted (" + std::string(std::strerror(err)) +
                       ", first on thread '" + thread +
                       "'): needs CAP_SYS_NICE or RLIMIT_RTPRIO (LimitRTPRIO= under systemd; "
                       "on CONFIG_RT_GROUP_SCHED kernels also an RT budget for the service's "
                       "cgroup). Running with normal scheduling; flight modes will not arm "
                       "unless bench mode is configured.");
  }
}

void note_affinity_failure(int err, const std::string& thread, int cpu) {
  auto& s = report_state();
  std::lock_guard lock(s.mutex);
  s.report.all_threads_pinned = false;
  if (!s.warned_sched) {
    // Affinity failures are rare (cpuset restrictions); report them through the same channel.
    warn_locked(s, "cannot pin thread '" + thread + "' to CPU " + std::to_string(cpu) + " (" +
                       std::strerror(err) + ")");
  }
}

}  // namespace

bool lock_process_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    auto& s = report_state();
    std::lock_guard lock(s.mutex);
    s.report.memory_locked = true;
    return true;
  }
  const int err = errno;
  auto& s = report_state();
  std::lock_guard lock(s.mutex);
  if (!s.warned_memlock) {
    s.warned_memlock = true;
    warn_locked(s, "mlockall not permitted (" + std::string(std::strerror(err)) +
                       "): needs CAP_IPC_LOCK or RLIMIT_MEMLOCK (LimitMEMLOCK=infinity under "
                       "systemd); page faults may stall the real-time threads");
  }
  return false;
}

RealtimeReport realtime_report() {
  auto& s = report_state();
  std::lock_guard lock(s.mutex);
  return s.report;
}

void reset_realtime_report_for_tests() {
  auto& s = report_state();
  std::lock_guard lock(s.mutex);
  s.report = RealtimeReport{};
  s.warned_sched = false;
  s.warned_memlock = false;
}

void set_realtime_warning_sink(std::function<void(const std::string&)> sink) {
  auto& s = report_state();
  std::lock_guard lock(s.mutex);
  s.sink = std::move(sink);
}

struct RtThread::State {
  ThreadSpec spec;
  std::function<void()> body;
  pthread_t handle{};
  std::atomic<bool> started{false};
  bool realtime = false;
  bool pinned = false;
};

namespace {

void prefault_stack(std::size_t bytes) {
  // Touch the pages now, while a fault is harmless; volatile keeps the stores.
  constexpr std::size_t kChunk = 4096;
  volatile unsigned char* probe = static_cast<unsigned char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += kChunk) {
    probe[i] = 0;
  }
}

void* trampoline(void* arg) {
  auto* st = static_cast<RtThread::State*>(arg);
  pthread_setname_np(pthread_self(), st->spec.name.substr(0, 15).c_str());
  if (st->spec.prefault_bytes > 0 && st->spec.prefault_bytes < st->spec.stack_bytes / 2) {
    prefault_stack(st->spec.prefault_bytes);
  }
  st->started.store(true, std::memory_order_release);
  st->started.notify_all();
  st->body();
  return nullptr;
}

}  // namespace

RtThread::RtThread(const ThreadSpec& spec, std::function<void()> body)
    : state_(new State{spec, std::move(body), {}, {}, false, false}) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  const auto min_stack = static_cast<std::size_t>(PTHREAD_STACK_MIN);
  const std::size_t stack = spec.stack_bytes < min_stack ? min_stack : spec.stack_bytes;
  pthread_attr_setstacksize(&attr, stack);
  pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
  sched_param param{};
  if (spec.priority > 0) {
    pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    param.sched_priority = spec.priority;
  } else {
    pthread_attr_setschedpolicy(&attr, SCHED_OTHER);
    param.sched_priority = 0;
  }
  pthread_attr_setschedparam(&attr, &param);
  if (spec.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(spec.cpu, &set);
    pthread_attr_setaffinity_np(&attr, sizeof(set), &set);
  }

  int rc = pthread_create(&state_->handle, &attr, trampoline, state_);
  state_->realtime = spec.priority > 0 && rc == 0;
  state_->pinned = spec.cpu >= 0 && rc == 0;
  if (rc == EPERM || rc == EINVAL) {
    // Not permitted (or the CPU is not in our cpuset): retry step by step, so we can say which.
    const int first = rc;
    pthread_attr_setinheritsched(&attr, PTHREAD_INHERIT_SCHED);
    rc = pthread_create(&state_->handle, &attr, trampoline, state_);
    state_->realtime = false;
    if (spec.priority > 0) {
      note_sched_failure(first, spec.name);
    }
    if (rc != 0 && spec.cpu >= 0) {
      cpu_set_t all;
      CPU_ZERO(&all);
      for (int c = 0; c < CPU_SETSIZE; ++c) {
        CPU_SET(c, &all);
      }
      pthread_attr_setaffinity_np(&attr, sizeof(all), &all);
      rc = pthread_create(&state_->handle, &attr, trampoline, state_);
      state_->pinned = false;
      note_affinity_failure(first, spec.name, spec.cpu);
    }
  }
  pthread_attr_destroy(&attr);
  if (rc != 0) {
    delete state_;
    state_ = nullptr;
    throw std::runtime_error("cannot start thread '" + spec.name + "': " + std::strerror(rc));
  }
  started_ = true;
  auto& s = report_state();
  std::lock_guard lock(s.mutex);
  ++s.report.threads_started;
}

RtThread::RtThread(RtThread&& other) noexcept
    : state_(std::exchange(other.state_, nullptr)),
      started_(std::exchange(other.started_, false)) {}

RtThread& RtThread::operator=(RtThread&& other) noexcept {
  if (this != &other) {
    join();
    delete state_;
    state_ = std::exchange(other.state_, nullptr);
    started_ = std::exchange(other.started_, false);
  }
  return *this;
}

RtThread::~RtThread() {
  join();
  delete state_;
}

void RtThread::join() {
  if (started_) {
    pthread_join(state_->handle, nullptr);
    started_ = false;
  }
}

bool RtThread::got_realtime() const noexcept {
  return state_ != nullptr && state_->realtime;
}
bool RtThread::got_affinity() const noexcept {
  return state_ != nullptr && state_->pinned;
}

void RtThread::wait_started() const {
  if (state_ != nullptr) {
    state_->started.wait(false, std::memory_order_acquire);
  }
}

}  // namespace deckhand
