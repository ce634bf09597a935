#include "drivers/imu/mip_driver.h"

#include <algorithm>
#include <cmath>

#include "core/clock.h"
#include "imu/stream_sample.h"

namespace deckhand::imu {
namespace {

using serial::IoResult;
using serial::SerialPort;
using serial::SerialStatus;

}  // namespace

MipDriver::MipDriver(const ImuConfig& config)
    : config_(config), clock_(mip::stream_clock(config)) {}

ImuStatus MipDriver::transact(SerialPort& port, std::span<const std::uint8_t> cmd, std::uint8_t set,
                              std::uint8_t command, int& nack, std::uint16_t* rate) {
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
    int code = -1;
    for (std::int64_t now = monotonic_ns(); code < 0 && now < deadline; now = monotonic_ns()) {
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
      parser_.feed(std::span(buf.data(), r.bytes), [&](const mip::Packet& p, std::size_t end) {
        if (code >= 0 || p.descriptor_set != set) {
          return;  // streamed data still arriving before "set idle" took effect, etc.
        }
        const int c = mip::ack_code(p, command);
        if (c >= 0) {
          code = c;
          reply_end = end;
          if (rate != nullptr) {
            *rate = mip::imu_base_rate(p);
          }
        }
      });
      if (code >= 0) {
        // Data right behind the reply (after "resume") belongs to the first poll().
        leftover_len_ = r.bytes - reply_end;
        std::copy(buf.begin() + static_cast<std::ptrdiff_t>(reply_end),
                  buf.begin() + static_cast<std::ptrdiff_t>(r.bytes), leftover_.begin());
        leftover_t_read_ns_ = t_read;
        parser_.reset();
      }
    }
    if (code == 0) {
      return ImuStatus::kOk;
    }
    if (code > 0) {
      nack = code;
      return ImuStatus::kNack;
    }
  }
  return ImuStatus::kNoReply;
}

StartupReport MipDriver::start(SerialPort& port) {
  StartupReport rep;
  parser_ = mip::Parser{};
  leftover_len_ = 0;
  mip::Buffer cmd;
  const auto run = [&](std::size_t len, std::uint8_t set, std::uint8_t command, const char* step,
                       std::uint16_t* rate) {
    rep.status = transact(port, std::span(cmd.data(), len), set, command, rep.nack_code, rate);
    if (rep.status != ImuStatus::kOk) {
      rep.failed_step = step;
      return false;
    }
    return true;
  };
  if (!run(mip::encode_ping(cmd), mip::kSetBase, mip::kCmdPing, "ping", nullptr) ||
      !run(mip::encode_set_idle(cmd), mip::kSetBase, mip::kCmdSetIdle, "set idle", nullptr)) {
    return rep;
  }
  port.discard_input();  // anything streamed before idle took effect
  parser_.reset();
  leftover_len_ = 0;
  std::uint16_t base = 0;
  if (!run(mip::encode_get_imu_base_rate(cmd), mip::kSet3dm, mip::kCmdGetImuBaseRate,
           "get IMU base rate", &base)) {
    return rep;
  }
  if (base == 0) {
    rep.status = ImuStatus::kBadReply;
    rep.failed_step = "get IMU base rate";
    return rep;
  }
  rep.base_rate_hz = base;
  const auto decimation = static_cast<std::uint16_t>(
      std::clamp(std::lround(static_cast<double>(base) / config_.rate_hz), 1L, 65535L));
  rep.decimation = decimation;
  std::array<mip::FormatEntry, mip::kStreamFields.size()> format{};
  for (std::size_t i = 0; i < format.size(); ++i) {
    format[i] = {mip::kStreamFields[i], decimation};
  }
  if (!run(mip::encode_imu_message_format(format, cmd), mip::kSet3dm, mip::kCmdImuMessageFormat,
           "IMU message format", nullptr) ||
      !run(mip::encode_resume(cmd), mip::kSetBase, mip::kCmdResume, "resume", nullptr)) {
    return rep;
  }
  clock_.reset();
  arrival_.reset();
  return rep;
}

std::size_t MipDriver::poll(SerialPort& port, int timeout_ms, SampleBuffer& out,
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
  parser_.feed(std::span(buf.data(), io.bytes), [&](const mip::Packet& p, std::size_t end) {
    if (p.descriptor_set != mip::kSetImuData) {
      return;  // a late reply: not a sample, not an error
    }
    const auto arrival = [&] {
      return arrival_.estimate(t_read, end, io.bytes, p.bytes.size(), char_ns);
    };
    if (n == out.size() ||
        !mip::stream_sample(p, decode_stats_, clock_, char_ns, arrival, out[n])) {
      ++stats_.rejected_packets;
      return;
    }
    ++n;
    ++stats_.samples;
  });
  return n;
}

ImuStats MipDriver::stats() const noexcept {
  ImuStats s = stats_;
  s.skipped_bytes = parser_.stats().skipped_bytes;
  s.bad_checksum = parser_.stats().bad_checksum;
  s.bad_layout = parser_.stats().bad_field_layout;
  s.clock_restarts = clock_.restarts();
  return s;
}

}  // namespace deckhand::imu
