// The PPM thread: fresh commands are mapped and sent, stale ones are not repeated (stop) or
// replaced by the failsafe frame (hold); no allocation after the first frame, with every
// emitter, on a stepped sender and on the real thread.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/alloc_counter.h"
#include "core/clock.h"
#include "drivers/ppm/encoder_emitter.h"
#include "drivers/ppm/file_emitter.h"
#include "drivers/ppm/gpio_emitter.h"
#include "drivers/ppm/ppm_sender.h"
#include "drivers/ppm/sbus_emitter.h"
#include "ppm_decode.h"

namespace deckhand {
namespace {

constexpr std::int64_t kTimeoutNs = 100'000'000;

// Counts frames and remembers the last one.
class CountingEmitter final : public PpmEmitter {
 public:
  int emit(const ChannelFrame& f, std::int64_t) noexcept override {
    last = f;
    ++stats_.frames;
    return 0;
  }
  std::int64_t frame_period_ns() const noexcept override { return 22'500'000; }
  const char* name() const noexcept override { return "counting"; }
  EmitterStats stats() const noexcept override { return stats_; }
  ChannelFrame last;

 private:
  EmitterStats stats_;
};

TimedStickCommand command(std::int64_t t, double roll) {
  TimedStickCommand c;
  c.t_ns = t;
  c.valid = true;
  c.command.roll = roll;
  c.command.collective = 0.5;
  c.command.armed = true;
  return c;
}

TEST(PpmSender, FreshCommandsAreMappedStaleOnesAreNotRepeated) {
  auto e = std::make_unique<CountingEmitter>();
  CountingEmitter* em = e.get();
  PpmSender s(std::move(e), default_ppm_config(), kTimeoutNs);
  s.step(0, 0);  // nothing published yet
  EXPECT_EQ(em->stats().frames, 0u);
  s.commands().publish(command(1'000'000'000, 1.0));
  s.step(0, 1'050'000'000);
  ASSERT_EQ(em->stats().frames, 1u);
  EXPECT_EQ(em->last.width_ns[0], 2'000'000);
  EXPECT_EQ(em->last.width_ns[2], 1'500'000);
  EXPECT_EQ(em->last.width_ns[5], 2'000'000);
  s.step(0, 1'150'000'000);  // 150 ms old: stop mode sends nothing
  EXPECT_EQ(em->stats().frames, 1u);
  EXPECT_EQ(s.stats().stale_frames, 2u);
}

TEST(PpmSender, HoldModeSendsTheFailsafeFrameWhenStale) {
  PpmConfig c = default_ppm_config();
  c.failsafe_mode = PpmFailsafeMode::kHold;
  auto e = std::make_unique<CountingEmitter>();
  CountingEmitter* em = e.get();
  PpmSender s(std::move(e), c, kTimeoutNs);
  s.commands().publish(command(0, 1.0));
  s.step(0, 200'000'000);
  ASSERT_EQ(em->stats().frames, 1u);
  EXPECT_EQ(em->last.width_ns[0], 1'500'000);
  EXPECT_EQ(em->last.width_ns[2], 1'000'000);  // collective failsafe
  EXPECT_EQ(em->last.width_ns[5], 1'000'000);  // disarmed
}

struct Pipe {
  int r = -1, w = -1;
  Pipe() {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
    r = fds[1];
    w = fds[0];
    ::fcntl(r, F_SETFL, O_NONBLOCK);
  }
  ~Pipe() { ::close(r); }
  void drain() const {
    char buf[4096];
    while (::read(r, buf, sizeof buf) > 0) {
    }
  }
};

class NullLine final : public GpioLine {
 public:
  int set(int) noexcept override { return 0; }
};

void expect_no_allocation(std::unique_ptr<PpmEmitter> e, const Pipe* pipe, bool real_time) {
  const char* name = e->name();
  PpmSender s(std::move(e), default_ppm_config(), kTimeoutNs);
  s.commands().publish(command(monotonic_ns(), 0.3));
  std::int64_t start = monotonic_ns() + 500'000;
  s.step(start, start);  // first frame: may set things up
  const AllocationScope scope;
  for (int k = 0; k < 20; ++k) {
    start += s.emitter().frame_period_ns();
    TimedStickCommand c = command(start, 0.01 * k);
    s.commands().publish(c);
    if (real_time) {
      s.step(monotonic_ns() + 200'000, monotonic_ns());
    } else {
      s.step(start, start);
    }
    if (pipe != nullptr) {
      pipe->drain();
    }
  }
  EXPECT_EQ(scope.allocations(), 0u) << name;
  EXPECT_EQ(s.stats().emit_errors, 0u) << name;
}

TEST(PpmSender, NoAllocationOnTheFramePathWithAnyEmitter) {
  ASSERT_TRUE(allocation_counter_active());
  {
    Pipe p;
    expect_no_allocation(std::make_unique<FileEmitter>(p.w, PpmTiming{}), &p, false);
  }
  {
    Pipe p;
    std::string why;
    auto link = EncoderLink::make_config(default_ppm_config(), &why);
    ASSERT_TRUE(link) << why;
    expect_no_allocation(std::make_unique<EncoderEmitter>(std::make_unique<FdStream>(p.w), *link),
                         &p, false);
  }
  {
    Pipe p;
    expect_no_allocation(std::make_unique<SbusEmitter>(std::make_unique<FdStream>(p.w), 14'000'000),
                         &p, false);
  }
  expect_no_allocation(
      std::make_unique<GpioEmitter>(std::make_unique<NullLine>(), PpmTiming{}, 50'000), nullptr,
      true);
}

TEST(PpmSender, RealThreadSendsCommandsAtTheFrameRateWithoutAllocating) {
  const std::string path =
      std::string(::testing::TempDir()) + "/deckhand_sender_" + std::to_string(::getpid()) + ".csv";
  std::string error;
  auto e = FileEmitter::open(path, PpmTiming{}, &error);
  ASSERT_TRUE(e) << error;
  PpmSender s(std::move(e), default_ppm_config(), kTimeoutNs);
  ThreadSpec spec;
  spec.name = "test-ppm";
  spec.priority = 0;
  s.start(spec);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < until) {
    s.commands().publish(command(monotonic_ns(), -0.5));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  s.stop();
  PpmSenderStats st;
  s.published().read(st);
  EXPECT_GE(st.frames, 5u);
  EXPECT_EQ(st.allocations, 0u);
  EXPECT_EQ(st.emit_errors, 0u);
  EXPECT_EQ(st.emitter.frames, st.frames - st.stale_frames);

  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::vector<test::LevelChange> changes;
  std::string line;
  std::getline(ss, line);
  while (std::getline(ss, line)) {
    long long f, k, t;
    int level;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lld,%lld,%lld,%d", &f, &k, &t, &level), 4);
    changes.push_back({static_cast<double>(t) / 1000.0, level});
  }
  const auto frames = test::decode_ppm(changes, false, 1e18);
  ASSERT_GE(frames.size(), 5u);
  for (const auto& fr : frames) {
    ASSERT_EQ(fr.channels_us.size(), 8u);
    EXPECT_NEAR(fr.channels_us[0], 1250.0, 1e-6);  // roll -0.5
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace deckhand
