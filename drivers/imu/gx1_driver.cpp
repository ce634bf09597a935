#include "drivers/imu/gx1_driver.h"

#include <algorithm>

#include "core/clock.h"
#include "imu/stream_sample.h"

namespace deckhand::imu {
namespace {

using serial::IoResult;
using serial::SerialPort;
using serial::SerialStatus;

}  // namespace

Gx1Driver::Gx1Driver(const ImuConfig& config)
    : config_(config), clock_(gx1::stream_clock(config)) {}

ImuStatus Gx1Driver::transact(SerialPort& port, std::span<const std::uint8_t> cmd,
                              std::uint8_t reply, gx1::Packet& out) {
  const auto timeout_ns = static_cast<std::int64_t>(config_.reply_timeout_ms * 1e6);
  std::array<std::uint8_t, kReadBytes> buf{};
  for (int attempt = 0; attempt < config_.retries; ++attempt) {
    IoResult w = port.write(cmd, static_cast<int>(config_.reply_timeout_ms));
    if (!w.ok()) {
      if (w.status != SerialStatus::kTimeout) {
        return status_of(w);
      }
      continue;
    }
    const std::int64_t deadline = monotonic_ns() + timeout_ns;
    bool got = false;
    for (std::int64_t now = monotonic_ns(); !got && now < deadline; now = monotonic_ns()) {
      const int wait_ms = static_cast<int>((deadline - now + kNsPerMs - 1) / kNsPerMs);
      IoResult r = port.read(buf, wait_ms);
      if (r.status == SerialStatus::kTimeout) {
        continue;
      }
      if (!r.ok()) {
        return status_of(r);
      }
      const std::int64_t t_read = monotonic_ns();
      std::size_t reply_end = 0;
      parser_.feed(std::span(buf.data(), r.bytes), [&](const gx1::Packet& p, std::size_t end) {
        // During start-up a data packet also proves continuous mode is on (some firmware
        // sends no acknowledgement); it is kept for poll() like what follows it.
        if (got) {
          return;
        }
        if (p.command == reply) {
          reply_end = end;
          got = true;
        } else if (reply == gx1::kCmdContinuous && p.command == config_.gx1_command) {
          reply_end = end - gx1::reply_length(p.command);
          got = true;
        }
        out = p;
      });
      if (got) {
        leftover_len_ = r.bytes - reply_end;
        std::copy(buf.begin() + static_cast<std::ptrdiff_t>(reply_end),
                  buf.begin() + static_cast<std::ptrdiff_t>(r.bytes), leftover_.begin());
        leftover_t_read_ns_ = t_read;
        parser_.reset();
      }
    }
    if (got) {
      return ImuStatus::kOk;
    }
  }
  return ImuStatus::kNoReply;
}

StartupReport Gx1Driver::start(SerialPort& port) {
  StartupReport rep;
  parser_ = gx1::Parser{};
  leftover_len_ = 0;
  // 1. Stop streaming, then wait for the line to go quiet (≤ 0.5 s) and drop what came.
  const auto stop = gx1::stop_continuous();
  IoResult w = port.write(stop, static_cast<int>(config_.reply_timeout_ms));
  if (!w.ok()) {
    rep.status = status_of(w);
    rep.failed_step = "stop continuous mode";
    return rep;
  }
  std::array<std::uint8_t, kReadBytes> buf{};
  const std::int64_t drain_until = monotonic_ns() + 500 * kNsPerMs;
  while (monotonic_ns() < drain_until) {
    IoResult r = port.read(buf, 30);
    if (r.status == SerialStatus::kTimeout) {
      break;
    }
    if (!r.ok()) {
      rep.status = status_of(r);
      rep.failed_step = "drain after stop";
      return rep;
    }
  }
  port.discard_input();
  parser_.reset();

  // 2. Gain scales from EEPROM.
  struct Read {
    std::uint16_t address;
    double* into;
    const char* step;
  };
  const Read reads[] = {
      {gx1::kEepromGyroGainScale, &gains_.gyro_gain_scale, "read gyro gain scale (EEPROM 130)"},
      {gx1::kEepromAccelGainScale, &gains_.accel_gain_scale, "read accel gain scale (EEPROM 230)"},
      {gx1::kEepromMagGainScale, &gains_.mag_gain_scale, "read mag gain scale (EEPROM 232)"}};
  for (const Read& r : reads) {
    gx1::Packet p;
    const auto cmd = gx1::read_eeprom(r.address);
    rep.status = transact(port, cmd, gx1::kCmdReadEeprom, p);
    if (rep.status != ImuStatus::kOk) {
      rep.failed_step = r.step;
      return rep;
    }
    if (p.words[0] == 0 || p.words[0] > 32767) {
      rep.status = ImuStatus::kBadReply;
      rep.failed_step = r.step;
      return rep;
    }
    *r.into = static_cast<double>(p.words[0]);
  }
  rep.accel_gain_scale = gains_.accel_gain_scale;
  rep.gyro_gain_scale = gains_.gyro_gain_scale;
  rep.mag_gain_scale = gains_.mag_gain_scale;

  // 3. Continuous mode.
  gx1::Packet ack;
  const auto go = gx1::start_continuous(config_.gx1_command);
  const std::uint8_t only[] = {config_.gx1_command};
  rep.status = transact(port, go, gx1::kCmdContinuous, ack);
  if (rep.status != ImuStatus::kOk) {
    rep.failed_step = "start continuous mode";
    return rep;
  }
  // What followed the acknowledgement in the same read waits in leftover_; from now on only
  // the streamed command's header can start a candidate.
  parser_.accept_only(only);
  clock_.reset();
  arrival_.reset();
  return rep;
}

std::size_t Gx1Driver::poll(SerialPort& port, int timeout_ms, SampleBuffer& out,
                            IoResult& io) noexcept {
  std::array<std::uint8_t, kReadBytes> buf;
  std::int64_t t_read;
  if (leftover_len_ > 0) {
    std::copy(leftover_.begin(), leftover_.begin() + static_cast<std::ptrdiff_t>(leftover_len_),
              buf.begin());
    io = {serial::SerialStatus::kOk, leftover_len_, 0};
    leftover_len_ = 0;
    t_read = leftover_t_read_ns_;
  } else {
    io = port.read(buf, timeout_ms);
    if (!io.ok()) {
      return 0;
    }
    t_read = monotonic_ns();
  }
  const std::int64_t char_ns = port.settings().char_time_ns();
  std::size_t n = 0;
  stats_.bytes += io.bytes;
  parser_.feed(std::span(buf.data(), io.bytes), [&](const gx1::Packet& p, std::size_t end) {
    const auto arrival = [&] {
      return arrival_.estimate(t_read, end, io.bytes, gx1::reply_length(p.command), char_ns);
    };
    if (n == out.size() || !gx1::stream_sample(p, gains_, clock_, arrival, out[n])) {
      ++stats_.rejected_packets;
      return;
    }
    ++n;
    ++stats_.samples;
  });
  return n;
}

ImuStats Gx1Driver::stats() const noexcept {
  ImuStats s = stats_;
  s.skipped_bytes = parser_.stats().skipped_bytes;
  s.bad_checksum = parser_.stats().bad_checksum;
  s.clock_restarts = clock_.restarts();
  return s;
}

}  // namespace deckhand::imu
