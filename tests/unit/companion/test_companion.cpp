// Companion mode without an autopilot: geodetic → NED, the SITL truth as a pose, the mission's
// command sequence, and the AutopilotLink against a scripted autopilot on the other end of a
// socket pair (streams asked for, clock sync at a 2× clock, IMU samples on our clock,
// LANDING_TARGET stamped in the autopilot's clock, stale and unordered sightings refused,
// heartbeat loss and regain, no allocation in poll()).
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <set>
#include <thread>
#include <vector>

#include "companion/autopilot_link.h"
#include "companion/geodetic.h"
#include "companion/mission.h"
#include "companion/truth_smoother.h"
#include "config/daemon_config.h"
#include "core/alloc_counter.h"
#include "core/clock.h"

namespace deckhand::companion {
namespace {

namespace tm = deckhand::telemetry;

TEST(AutopilotConfig, LinksAndErrors) {
  std::string why;
  auto tcp = parse_link_spec("tcp:127.0.0.1:5760", &why);
  ASSERT_TRUE(tcp);
  EXPECT_EQ(tcp->kind, LinkKind::kTcp);
  EXPECT_EQ(tcp->port, 5760);
  auto ser = parse_link_spec("serial:/dev/ttyAMA0:57600", &why);
  ASSERT_TRUE(ser);
  EXPECT_EQ(ser->device, "/dev/ttyAMA0");
  EXPECT_EQ(ser->baud, 57600u);
  auto ser2 = parse_link_spec("serial:/dev/serial/by-id/usb-FTDI_X-if00-port0", &why);
  ASSERT_TRUE(ser2);
  EXPECT_EQ(ser2->baud, 921600u);
  EXPECT_EQ(ser2->device, "/dev/serial/by-id/usb-FTDI_X-if00-port0");
  EXPECT_EQ(parse_link_spec("udp:0.0.0.0:14550", &why)->kind, LinkKind::kUdpListen);
  EXPECT_EQ(parse_link_spec("udpout:10.0.0.2:14580", &why)->kind, LinkKind::kUdpOut);
  for (const char* bad : {"tcp:localhost:5760", "tcp:127.0.0.1", "tcp:127.0.0.1:70000",
                          "ftp:1.2.3.4:5", "serial:", "5760"}) {
    EXPECT_FALSE(parse_link_spec(bad, &why)) << bad;
    EXPECT_NE(why.find(bad), std::string::npos) << why;
  }
  // In a config: the key and line are named; companion mode needs the autopilot's IMU.
  const TomlDocument doc =
      TomlDocument::parse("[autopilot]\nenabled = true\nlink = \"tcp:here:1\"\n", "d.toml");
  TableReader root = doc.root();
  try {
    (void)read_daemon_config(root);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("autopilot.link"), std::string::npos) << e.what();
  }
  const TomlDocument doc2 = TomlDocument::parse("[autopilot]\nenabled = true\n", "d.toml");
  TableReader root2 = doc2.root();
  EXPECT_THROW((void)read_daemon_config(root2), ConfigError);  // [imu] protocol is "none"
  const TomlDocument doc3 = TomlDocument::parse(
      "[autopilot]\nenabled = true\nlanding_target = \"px4\"\n[imu]\nprotocol = "
      "\"mavlink\"\n",
      "d.toml");
  TableReader root3 = doc3.root();
  const DaemonConfig c = read_daemon_config(root3);
  EXPECT_TRUE(c.autopilot.enabled);
  EXPECT_EQ(c.autopilot.landing_target, LandingTargetForm::kPx4);
  EXPECT_EQ(c.imu.protocol, imu::ImuProtocol::kMavlink);
  // Companion mode starts the EKF with the autopilot's speeds in mind; a pilot's hover does not.
  EXPECT_DOUBLE_EQ(c.ekf.init_velocity_sigma_m_s, 3.0);
  EXPECT_DOUBLE_EQ(default_daemon_config().ekf.init_velocity_sigma_m_s, 0.3);
  const TomlDocument doc4 = TomlDocument::parse(
      "[autopilot]\nenabled = true\nekf_init_velocity_sigma_m_s = 1.5\n[imu]\nprotocol = "
      "\"mavlink\"\n[ekf]\ninit_velocity_sigma_m_s = 2.0\n",
      "d.toml");
  TableReader root4 = doc4.root();
  EXPECT_DOUBLE_EQ(read_daemon_config(root4).ekf.init_velocity_sigma_m_s, 2.0);  // the larger
}

TEST(Geodetic, NorthEastDownFromTheOrigin) {
  const GeoOrigin o{-353632610, 1491652300, 584.0};
  const Vec3 here = ned_from_geodetic(o, o.lat_e7, o.lon_e7, 584.0);
  EXPECT_LT(here.norm(), 1e-9);
  // 1e-5 degree of latitude at 35.36° S is 1.10947 m (WGS-84 meridian radius
  // a(1-e²)/(1-e² sin²φ)^1.5); of longitude 0.90883 m (normal radius a/√(1-e² sin²φ) × cos φ).
  const Vec3 n = ned_from_geodetic(o, o.lat_e7 + 100, o.lon_e7, 583.0);
  EXPECT_NEAR(n(0), 1.10947, 1e-5);
  EXPECT_NEAR(n(1), 0.0, 1e-9);
  EXPECT_NEAR(n(2), 1.0, 1e-9);  // 1 m lower = +1 down
  const Vec3 e = ned_from_geodetic(o, o.lat_e7, o.lon_e7 - 100, 584.0);
  EXPECT_NEAR(e(1), -0.90883, 1e-5);
}

TEST(Geodetic, TruthAsTheBodyPoseInTheTargetFrame) {
  tm::SimState s;
  s.lat_int = -353632610 + 90;  // ~1 m north
  s.lon_int = 1491652300;
  s.alt = 586.0F;  // 2 m up
  s.yaw = static_cast<float>(kPi / 2);
  const GeoOrigin o{-353632610, 1491652300, 584.0};
  const TruthState t = truth_from_sim_state(s, o);
  TargetPlacement target;  // at home, x north
  const Pose p = target_from_body(t, target);
  EXPECT_NEAR(p.p(0), 0.9983, 1e-3);
  EXPECT_NEAR(p.p(2), -2.0, 1e-6);
  // A target turned by 90° sees the same vehicle on its −y side.
  target.yaw_rad = kPi / 2;
  const Pose q = target_from_body(t, target);
  EXPECT_NEAR(q.p(1), -0.9983, 1e-3);
  EXPECT_NEAR(euler_from_rotation(q.R).yaw_rad, 0.0, 1e-6);
}

// SIM_STATE's 1e-7° positions, truncated toward zero as ArduPilot's (int32_t) does (1.1 cm north,
// 0.9 cm east here): the truth a SITL camera renders from, recovered from the exact velocity.
tm::SimState truncated_sim_state(const GeoOrigin& o, const Vec2& quantum, const Vec2& p,
                                 const Vec2& v) {
  tm::SimState s;
  const double lat = o.lat_e7 + p(0) / quantum(0), lon = o.lon_e7 + p(1) / quantum(1);
  s.lat_int = static_cast<std::int32_t>(lat);  // toward zero
  s.lon_int = static_cast<std::int32_t>(lon);
  s.vn = static_cast<float>(v(0));
  s.ve = static_cast<float>(v(1));
  return s;
}

TEST(TruthSmoother, RecoversTheTruthBelowTheQuantum) {
  const GeoOrigin o{-353632610, 1491652300, 584.0};
  const Vec2 quantum = ned_from_geodetic(o, o.lat_e7 + 1, o.lon_e7 + 1, 584.0).head<2>().cwiseAbs();
  const Vec2 P(3.2, -2.4);
  const double w = 2.0 * kPi * 0.5;
  // From rest to rest over 3.2 m north and 2.4 m west, a hover that sways by millimetres, a slow
  // drift west (a descent).
  auto truth = [&](double t, Vec2& p, Vec2& v) {
    if (t < 8.0) {
      p = P * 0.5 * (1.0 - std::cos(kPi * t / 8.0));
      v = P * (kPi / 16.0) * std::sin(kPi * t / 8.0);
    } else if (t < 18.0) {
      const double tau = t - 8.0;
      p = P + 0.002 * Vec2(std::sin(w * tau), std::cos(w * tau) - 1.0);
      v = 0.002 * w * Vec2(std::cos(w * tau), -std::sin(w * tau));
    } else {
      const Vec2 p18 = P + 0.002 * Vec2(std::sin(w * 10.0), std::cos(w * 10.0) - 1.0);
      v = Vec2(0.0, -0.01);
      p = p18 + v * (t - 18.0);
    }
  };
  TruthSmoother sm;
  double worst_raw = 0.0, worst_smooth = 0.0;
  const std::int64_t t0 = 1'000'000'000;
  for (int k = 0; k <= 50 * 25; ++k) {
    const double t = k * 0.02;
    Vec2 p, v;
    truth(t, p, v);
    const tm::SimState s = truncated_sim_state(o, quantum, p, v);
    const Vec2 fix = sm.add(s, t0 + static_cast<std::int64_t>(std::llround(t * 1e9)));
    const Vec2 raw = ned_from_geodetic(o, s.lat_int, s.lon_int, 0.0).head<2>();
    // Within the cell, or half a quantum beyond it just after a crossing.
    ASSERT_LE(fix.cwiseAbs().maxCoeff(), 1.5 * quantum.maxCoeff() + 1e-12);
    if (t >= 8.0) {  // after the approach has crossed a few hundred cells
      worst_raw = std::max(worst_raw, (raw - p).cwiseAbs().maxCoeff());
      worst_smooth = std::max(worst_smooth, (raw + fix - p).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(worst_raw, 0.008);  // the truncated truth is off by up to a quantum
  // The smoothed one by a fraction of it (in motion well within a millimetre; a 10 s hover in one
  // cell draws it toward that cell's centre).
  EXPECT_LT(worst_smooth, 0.0025);
  // At rest from the start, or with no clock yet: the cell's centre, half a quantum at most.
  TruthSmoother still;
  const Vec2 p(0.1234, -0.0567);
  for (int k = 0; k < 100; ++k) {
    const tm::SimState s = truncated_sim_state(o, quantum, p, Vec2::Zero());
    const Vec2 fix = still.add(s, k == 0 ? 0 : t0 + k * 20'000'000LL);
    const Vec2 raw = ned_from_geodetic(o, s.lat_int, s.lon_int, 0.0).head<2>();
    EXPECT_LE((raw + fix - p).cwiseAbs().maxCoeff(), 0.5 * quantum.maxCoeff() + 1e-9);
    EXPECT_NEAR(fix(0), -0.5 * quantum(0), 1e-9);  // south of a southern latitude's truncation
    EXPECT_NEAR(fix(1), 0.5 * quantum(1), 1e-9);   // east of an eastern longitude's
  }
}

AutopilotStatus ready_status() {
  AutopilotStatus s;
  s.heartbeat_ok = true;
  s.have_local = true;
  s.ekf_flags = 0x1F;
  return s;
}

TEST(Mission, FliesTheSequenceAndRepeatsWhatWasNotDone) {
  MissionPlan plan;
  plan.takeoff_m = 2.0;
  plan.target_ne = Vec2(4.0, -3.0);  // 5 m away
  plan.approach_offset_m = 1.0;
  plan.speedup = 2.0;
  plan.settle_s = 0.5;
  Mission m(plan);
  std::vector<OutgoingCommand> sent;
  auto send = [&](const OutgoingCommand& c) { sent.push_back(c); };
  AutopilotStatus s;
  std::int64_t t = kNsPerS;
  auto step = [&](double dt) {
    t += static_cast<std::int64_t>(dt * 1e9);
    return m.step(s, t, send);
  };
  EXPECT_EQ(step(0.1), MissionPhase::kWaitLink);
  s = ready_status();
  EXPECT_EQ(step(0.1), MissionPhase::kWaitEkf);
  EXPECT_EQ(step(0.1), MissionPhase::kSpeedup);
  EXPECT_EQ(step(0.1), MissionPhase::kGuided);
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].kind, OutgoingCommand::Kind::kParamSet);
  EXPECT_STREQ(sent[0].param.param_id.data(), "SIM_SPEEDUP");
  step(0.1);
  step(0.5);  // not repeated within a second
  step(0.6);  // repeated: the mode did not change
  ASSERT_EQ(sent.size(), 3u);
  EXPECT_EQ(sent[2].command.command, tm::kCmdDoSetMode);
  EXPECT_FLOAT_EQ(sent[2].command.param[1], 4.0F);
  s.custom_mode = kCopterGuided;
  EXPECT_EQ(step(0.1), MissionPhase::kArm);
  step(0.1);
  EXPECT_EQ(sent.back().command.command, tm::kCmdComponentArmDisarm);
  s.armed = true;
  EXPECT_EQ(step(0.1), MissionPhase::kTakeoff);
  step(0.1);
  EXPECT_EQ(sent.back().command.command, tm::kCmdNavTakeoff);
  EXPECT_FLOAT_EQ(sent.back().command.param[6], 2.0F);
  s.local.z = -1.95F;
  EXPECT_EQ(step(0.1), MissionPhase::kApproach);
  step(0.1);
  ASSERT_EQ(sent.back().kind, OutgoingCommand::Kind::kPositionTarget);
  // 1 m short of (4, -3): (3.2, -2.4) at 2 m.
  EXPECT_NEAR(sent.back().position.x, 3.2, 1e-5);
  EXPECT_NEAR(sent.back().position.y, -2.4, 1e-5);
  EXPECT_NEAR(sent.back().position.z, -2.0, 1e-5);
  s.local.x = 3.2F;
  s.local.y = -2.4F;
  EXPECT_EQ(step(0.1), MissionPhase::kApproach);
  EXPECT_EQ(step(0.3), MissionPhase::kApproach);  // settling
  EXPECT_EQ(step(0.3), MissionPhase::kLand);
  step(0.1);
  EXPECT_FLOAT_EQ(sent.back().command.param[1], 9.0F);
  s.custom_mode = kCopterLand;
  EXPECT_EQ(step(0.1), MissionPhase::kLand);
  s.armed = false;
  EXPECT_EQ(step(0.1), MissionPhase::kLanded);
}

TEST(Mission, TimesOut) {
  MissionPlan plan;
  plan.phase_timeout_s = 5.0;
  Mission m(plan);
  AutopilotStatus s = ready_status();
  auto send = [](const OutgoingCommand&) {};
  m.step(s, kNsPerS, send);
  EXPECT_EQ(m.step(s, 7 * kNsPerS, send), MissionPhase::kFailed);
  EXPECT_STRNE(m.failure(), "");
}

// A ByteLink over one end of a socket pair (the test plays the autopilot on the other).
class PairLink final : public ByteLink {
 public:
  explicit PairLink(int fd) : fd_(fd) {}
  bool open() noexcept override { return fd_ >= 0; }
  void close() noexcept override { closed_ = true; }
  bool is_open() const noexcept override { return !closed_; }
  long read(std::span<std::uint8_t> out, int timeout_ms) noexcept override {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) {
      return 0;
    }
    const ssize_t n = ::recv(fd_, out.data(), out.size(), MSG_DONTWAIT);
    return n > 0 ? static_cast<long>(n) : (n == 0 ? -1 : 0);
  }
  bool write(std::span<const std::uint8_t> f) noexcept override {
    return ::send(fd_, f.data(), f.size(), MSG_DONTWAIT | MSG_NOSIGNAL) ==
           static_cast<ssize_t>(f.size());
  }
  const char* name() const noexcept override { return "pair"; }
  bool closed_ = false;

 private:
  int fd_;
};

// The scripted autopilot: its clock runs at `rate` × ours from `boot_ns`.
struct FakeAutopilot {
  explicit FakeAutopilot(int f) : fd(f) {}
  int fd;
  tm::MavlinkEncoder enc{1, 1};
  tm::MavlinkParser parser;
  double rate = 2.0;
  std::int64_t boot_ns = monotonic_ns();
  std::vector<tm::Message> got;
  std::int64_t now_remote() const {
    return static_cast<std::int64_t>(static_cast<double>(monotonic_ns() - boot_ns) * rate);
  }
  template <class M>
  void send(const M& m) {
    std::array<std::uint8_t, tm::kMaxFrameBytes> b{};
    const std::size_t n = enc.encode(m, b);
    ASSERT_EQ(::send(fd, b.data(), n, 0), static_cast<ssize_t>(n));
  }
  // Reads what deckhand sent; answers TIMESYNC requests.
  void pump() {
    std::array<std::uint8_t, 4096> b{};
    for (;;) {
      const ssize_t n = ::recv(fd, b.data(), b.size(), MSG_DONTWAIT);
      if (n <= 0) {
        return;
      }
      parser.feed(std::span<const std::uint8_t>(b.data(), static_cast<std::size_t>(n)),
                  [&](const tm::Frame& f) {
                    const tm::Message m = tm::decode(f);
                    if (const auto* ts = std::get_if<tm::Timesync>(&m); ts && ts->tc1 == 0) {
                      tm::Timesync a;
                      a.tc1 = now_remote();
                      a.ts1 = ts->ts1;
                      send(a);
                    }
                    got.push_back(m);
                  });
    }
  }
  template <class M>
  std::vector<M> all() const {
    std::vector<M> out;
    for (const auto& m : got) {
      if (const auto* x = std::get_if<M>(&m)) {
        out.push_back(*x);
      }
    }
    return out;
  }
};

TEST(AutopilotLink, TalksToAnAutopilot) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  PairLink transport(sv[0]);
  AutopilotConfig cfg;
  cfg.heartbeat_timeout_s = 0.5;
  cfg.timesync_rate_hz = 20.0;
  cfg.max_sighting_age_s = 0.3;
  AutopilotLink link(cfg, transport, nullptr, true);
  FakeAutopilot ap(sv[1]);
  std::array<est::ImuSample, 32> imu{};
  std::vector<est::ImuSample> samples;
  auto run = [&](double seconds, bool with_heartbeat) {
    const std::int64_t end = monotonic_ns() + static_cast<std::int64_t>(seconds * 1e9);
    std::int64_t next_hb = 0;
    while (monotonic_ns() < end) {
      if (with_heartbeat && monotonic_ns() >= next_hb) {
        tm::Heartbeat hb;
        hb.type = 2;
        hb.autopilot = 3;
        hb.base_mode = 128 | 1;
        hb.custom_mode = 4;
        ap.send(hb);
        next_hb = monotonic_ns() + 200 * kNsPerMs;
      }
      tm::HighresImu h;
      h.time_usec = static_cast<std::uint64_t>(ap.now_remote() / 1000);
      h.zacc = -9.8F;
      h.xgyro = 0.01F;
      ap.send(h);
      const std::size_t n = link.poll(imu, 10);
      samples.insert(samples.end(), imu.begin(), imu.begin() + static_cast<long>(n));
      ap.pump();
    }
  };
  run(1.2, true);
  const AutopilotStatus& s = link.status();
  EXPECT_TRUE(s.heartbeat_ok);
  EXPECT_TRUE(s.armed);
  EXPECT_EQ(s.custom_mode, 4u);
  // Streams asked for: HIGHRES_IMU and SIM_STATE among them.
  std::set<int> asked;
  for (const auto& c : ap.all<tm::CommandLong>()) {
    if (c.command == tm::kCmdSetMessageInterval) {
      asked.insert(static_cast<int>(c.param[0]));
    }
  }
  EXPECT_TRUE(asked.count(105) == 1 && asked.count(108) == 1 && asked.count(30) == 1);
  EXPECT_FALSE(ap.all<tm::Heartbeat>().empty());
  EXPECT_EQ(ap.all<tm::Heartbeat>()[0].type, 18);  // MAV_TYPE_ONBOARD_CONTROLLER
  // Clock: rate 2 from the round trips.
  ASSERT_TRUE(link.clock_sync().valid());
  EXPECT_TRUE(link.clock_sync().from_round_trips());
  EXPECT_NEAR(link.clock_sync().rate(), 2.0, 0.02);
  // IMU samples on our clock, increasing, near their arrival.
  ASSERT_GT(samples.size(), 20u);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_GT(samples[i].t_ns, samples[i - 1].t_ns);
  }
  EXPECT_NEAR(static_cast<double>(monotonic_ns() - samples.back().t_ns) * 1e-9, 0.0, 0.05);
  EXPECT_NEAR(samples.back().accel_m_s2(2), -9.8, 1e-6);

  // Sightings: one fresh, one stale, one older than the fresh one.
  const std::int64_t now = monotonic_ns();
  ASSERT_TRUE(link.offer_sighting({now - 20 * kNsPerMs, Vec3(0.1, 0.2, 1.5)}));
  ASSERT_TRUE(link.offer_sighting({now - 500 * kNsPerMs, Vec3(0.1, 0.2, 1.5)}));
  ASSERT_TRUE(link.offer_sighting({now - 30 * kNsPerMs, Vec3(0.1, 0.2, 1.5)}));
  std::size_t allocations = 0;
  {
    AllocationScope scope;
    for (int i = 0; i < 20; ++i) {
      (void)link.poll(imu, 5);
    }
    allocations = scope.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  ap.pump();
  const auto lts = ap.all<tm::LandingTarget>();
  ASSERT_EQ(lts.size(), 1u);
  EXPECT_EQ(lts[0].frame, tm::kMavFrameBodyFrd);
  EXPECT_NEAR(lts[0].distance, Vec3(0.1, 0.2, 1.5).norm(), 1e-6);
  // Stamped with the capture time in the autopilot's clock (2× ours from boot).
  const double want_us = static_cast<double>(now - 20 * kNsPerMs - ap.boot_ns) * 2.0 / 1e3;
  EXPECT_NEAR(static_cast<double>(lts[0].time_usec), want_us, 5000.0);
  EXPECT_EQ(link.status().counters.stale_sightings, 1u);
  EXPECT_EQ(link.status().counters.unordered_sightings, 1u);

  // The autopilot falls silent: heartbeat lost; then back.
  run(0.8, false);
  EXPECT_FALSE(link.status().heartbeat_ok);
  EXPECT_EQ(link.status().counters.heartbeat_losses, 1u);
  run(0.5, true);
  EXPECT_TRUE(link.status().heartbeat_ok);
  EXPECT_EQ(link.status().counters.heartbeat_regains, 1u);
  ::close(sv[0]);
  ::close(sv[1]);
}

// Threads as in the daemon: one producer of sightings (dh-vision), one of commands (the
// control thread), the link thread polling; every sighting that is fresh and newer arrives as
// one LANDING_TARGET, every command once (TSan runs this).
TEST(AutopilotLink, ProducersOnOtherThreads) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  PairLink transport(sv[0]);
  AutopilotConfig cfg;
  cfg.timesync_rate_hz = 50.0;
  AutopilotLink link(cfg, transport, nullptr);
  FakeAutopilot ap(sv[1]);
  std::atomic<bool> done{false};
  std::atomic<int> offered{0};
  std::thread vision([&] {
    for (int i = 0; i < 200; ++i) {
      while (!link.offer_sighting({monotonic_ns(), Vec3(0.0, 0.1, 2.0)})) {
        std::this_thread::yield();
      }
      offered.fetch_add(1);
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  std::thread control([&] {
    for (int i = 0; i < 30; ++i) {
      while (!link.offer_command(command_long(tm::kCmdDoSetMode, {1, 4, 0, 0, 0, 0, 0}))) {
        std::this_thread::yield();
      }
    }
  });
  std::array<est::ImuSample, 32> imu{};
  const std::int64_t end = monotonic_ns() + 5 * kNsPerS;
  while (monotonic_ns() < end && !done.load()) {
    tm::Heartbeat hb;
    hb.type = 2;
    ap.send(hb);
    (void)link.poll(imu, 2);
    ap.pump();
    done = offered.load() == 200 && link.status().counters.sightings == 200;
  }
  vision.join();
  control.join();
  for (int i = 0; i < 10; ++i) {
    (void)link.poll(imu, 2);
  }
  ap.pump();
  const LinkCounters& c = link.status().counters;
  EXPECT_EQ(c.sightings, 200u);
  // Sightings that came before the clock was synchronised cannot be stamped: counted.
  EXPECT_EQ(c.landing_targets + c.unusable_sightings + c.unordered_sightings, 200u);
  EXPECT_GT(c.landing_targets, 150u);
  EXPECT_EQ(ap.all<tm::LandingTarget>().size(), c.landing_targets);
  std::size_t modes = 0;
  for (const auto& cmd : ap.all<tm::CommandLong>()) {
    modes += cmd.command == tm::kCmdDoSetMode ? 1 : 0;
  }
  EXPECT_EQ(modes, 30u);
  ::close(sv[0]);
  ::close(sv[1]);
}

}  // namespace
}  // namespace deckhand::companion
