#pragma once
// Device emulators for the serial IMUs, speaking each protocol byte-exactly on the master side
// of a pty, built on the project's own device-side encoders. They record every command the host
// sent (to check the start-up dialogue) and every data packet they sent (to check values), and
// inject faults into the stream: split writes, garbage bursts, bad checksums, a slow trickle and
// pauses in the middle of a packet. Test-only; each runs one thread and is driven by the test.
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <random>
#include <span>
#include <thread>
#include <vector>

#include "imu/gx1_protocol.h"
#include "imu/mip_protocol.h"
#include "tests/support/pty_pair.h"

namespace deckhand::testing {

struct StreamFaults {
  int split_every = 0;         // every k-th packet written in 2–4 pieces with short gaps
  int garbage_every = 0;       // a burst of garbage (rich in header bytes) before every k-th
  int bad_checksum_every = 0;  // every k-th packet with one bit flipped (not counted as sent)
  int pause_every = 0;         // every k-th packet paused in the middle for pause_ms
  int pause_ms = 60;
  bool trickle = false;  // one byte at a time, ~300 µs apart
};

// The state a device reports for its sample number i: distinct, recoverable values.
inline imu::gx1::DeviceState sample_state(int i) {
  imu::gx1::DeviceState s;
  s.attitude_NB = {0.2 * std::sin(0.01 * i), 0.1 * std::cos(0.013 * i), -3.0 + 0.001 * i};
  s.accel_B_m_s2 = Vec3(0.3 * std::sin(0.02 * i), -0.2, -9.80665 + 0.01 * (i % 7));
  s.gyro_B_rad_s = Vec3(0.5 * std::sin(0.03 * i), 0.001 * i, -0.25);
  return s;
}

class EmulatorBase {
 public:
  explicit EmulatorBase(PtyPair& pty, StreamFaults faults, std::uint64_t seed)
      : pty_(pty), faults_(faults), rng_(seed) {}
  virtual ~EmulatorBase() { stop(); }

  void start() {
    thread_ = std::thread([this] { run(); });
  }
  void stop() {
    quit_ = true;
    if (thread_.joinable()) {
      thread_.join();
    }
  }
  // Good data packets to send once streaming (re)starts after the host's set-up.
  void set_samples_to_send(int n) { to_send_ = n; }
  std::vector<std::vector<std::uint8_t>> commands() {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  std::vector<int> sent_indices() {
    std::lock_guard lock(mutex_);
    return sent_;
  }
  bool done_sending() const { return done_.load(); }
  void set_mute(bool mute) { mute_ = mute; }

 protected:
  virtual void on_input(std::span<const std::uint8_t> bytes) = 0;
  // Encodes data packet i into out; returns its length.
  virtual std::size_t encode_sample(int i, std::span<std::uint8_t> out) = 0;

  void record_command(std::span<const std::uint8_t> c) {
    std::lock_guard lock(mutex_);
    commands_.emplace_back(c.begin(), c.end());
  }
  void reply(std::span<const std::uint8_t> bytes) {
    if (!mute_) {
      write_split(bytes, /*split=*/true);
    }
  }
  // Each "start streaming" sends set_samples_to_send() good packets, then falls silent.
  void begin_streaming() {
    streaming_ = true;
    fresh_ = true;
    next_ = 0;
    sent_this_session_ = 0;
  }
  void end_streaming() { streaming_ = false; }

 private:
  void write_split(std::span<const std::uint8_t> bytes, bool split) {
    if (faults_.trickle) {
      for (std::uint8_t b : bytes) {
        pty_.write_all(std::span(&b, 1));
        std::this_thread::sleep_for(std::chrono::microseconds(300));
      }
      return;
    }
    if (!split || bytes.size() < 4) {
      pty_.write_all(bytes);
      return;
    }
    std::size_t pos = 0;
    const int pieces = 2 + static_cast<int>(rng_() % 3);
    for (int k = 0; k < pieces - 1; ++k) {
      const std::size_t len = 1 + rng_() % (bytes.size() - pos - 1);
      pty_.write_all(bytes.subspan(pos, len));
      pos += len;
      std::this_thread::sleep_for(std::chrono::microseconds(200 + rng_() % 800));
      if (pos + 1 >= bytes.size()) {
        break;
      }
    }
    pty_.write_all(bytes.subspan(pos));
  }

  void send_one() {
    const int i = next_++;
    std::array<std::uint8_t, imu::mip::kMaxPacketBytes> pkt{};
    std::size_t n = encode_sample(fresh_ ? i : -1 - i, pkt);
    std::span<std::uint8_t> p(pkt.data(), n);
    const int k = i + 1;
    if (fresh_ && faults_.garbage_every > 0 && k % faults_.garbage_every == 0) {
      std::uint8_t junk[24];
      for (auto& b : junk) {
        const std::uint8_t headers[] = {0x31, 0x10, 0x28, 0x0C, 0x75, 0x65, 0x80};
        b = (rng_() % 2) ? headers[rng_() % 7] : static_cast<std::uint8_t>(rng_());
      }
      pty_.write_all(std::span(junk, 1 + rng_() % sizeof junk));
    }
    bool good = true;
    if (fresh_ && faults_.bad_checksum_every > 0 && k % faults_.bad_checksum_every == 0) {
      p[n / 2] ^= 0x10;
      good = false;
    }
    if (fresh_ && faults_.pause_every > 0 && k % faults_.pause_every == 0) {
      pty_.write_all(p.first(n / 2));
      std::this_thread::sleep_for(std::chrono::milliseconds(faults_.pause_ms));
      pty_.write_all(p.subspan(n / 2));
    } else {
      write_split(p, fresh_ && faults_.split_every > 0 && k % faults_.split_every == 0);
    }
    if (fresh_ && good) {
      std::lock_guard lock(mutex_);
      sent_.push_back(i);
      if (++sent_this_session_ >= to_send_) {
        streaming_ = false;
        done_ = true;
      }
    }
  }

  void run() {
    std::array<std::uint8_t, 512> buf{};
    while (!quit_) {
      pollfd p{pty_.master_fd(), POLLIN, 0};
      if (::poll(&p, 1, 1) > 0 && (p.revents & POLLIN) != 0) {
        const ssize_t n = ::read(pty_.master_fd(), buf.data(), buf.size());
        if (n > 0) {
          on_input(std::span(buf.data(), static_cast<std::size_t>(n)));
        }
      }
      if (streaming_ && !mute_) {
        send_one();
      }
    }
  }

  PtyPair& pty_;
  StreamFaults faults_;
  std::mt19937_64 rng_;
  std::thread thread_;
  std::atomic<bool> quit_{false};
  std::atomic<bool> done_{false};
  std::atomic<bool> mute_{false};
  std::mutex mutex_;
  std::vector<std::vector<std::uint8_t>> commands_;
  std::vector<int> sent_;
  int to_send_ = 100;
  int sent_this_session_ = 0;

 protected:
  bool streaming_ = true;  // a unit left streaming by its last user
  bool fresh_ = false;     // streaming started by this host (stale stream before)
  int next_ = 0;
};

// 3DM-GX1: one-byte and three-byte commands, fixed-length replies.
class Gx1Emulator : public EmulatorBase {
 public:
  static constexpr std::uint16_t kTickBase = 65000;  // wraps soon after start
  Gx1Emulator(PtyPair& pty, StreamFaults faults = {}, std::uint64_t seed = 1)
      : EmulatorBase(pty, faults, seed) {
    eeprom_[imu::gx1::kEepromGyroGainScale] = 7000;
    eeprom_[imu::gx1::kEepromAccelGainScale] = 8500;
    eeprom_[imu::gx1::kEepromMagGainScale] = 2000;
  }
  // The thread must stop before this class's members go (the base destructor runs too late).
  ~Gx1Emulator() override { stop(); }
  imu::gx1::Gains gains() const { return {8500, 7000, 2000}; }
  std::uint8_t streaming_command() const { return command_; }

 protected:
  void on_input(std::span<const std::uint8_t> bytes) override {
    for (std::uint8_t b : bytes) {
      pending_.push_back(b);
      const std::size_t need =
          pending_[0] == imu::gx1::kCmdContinuous || pending_[0] == imu::gx1::kCmdReadEeprom ? 3
                                                                                             : 1;
      if (pending_.size() < need) {
        continue;
      }
      record_command(pending_);
      handle(pending_);
      pending_.clear();
    }
  }
  std::size_t encode_sample(int i, std::span<std::uint8_t> out) override {
    const auto ticks = static_cast<std::uint16_t>(kTickBase + 2 * (i < 0 ? 0 : i));
    const auto s = sample_state(i < 0 ? 0 : i);
    if (command_ == imu::gx1::kCmdQuaternionVectors) {
      return imu::gx1::encode_quaternion_vectors(s, gains(), ticks, out);
    }
    return imu::gx1::encode_euler_accel_rate(s, gains(), ticks, out);
  }

 private:
  void handle(const std::vector<std::uint8_t>& c) {
    std::array<std::uint8_t, 7> r{};
    if (c[0] == imu::gx1::kCmdContinuous) {
      if (c[2] == 0) {
        end_streaming();
        return;
      }
      command_ = c[2];
      const std::uint16_t w[] = {c[2], ticks_};
      reply(std::span(r.data(), imu::gx1::encode_reply(imu::gx1::kCmdContinuous, w, r)));
      begin_streaming();
    } else if (c[0] == imu::gx1::kCmdReadEeprom) {
      const auto addr = static_cast<std::uint16_t>((c[1] << 8) | c[2]);
      const std::uint16_t w[] = {eeprom_.count(addr) ? eeprom_[addr] : std::uint16_t{0}, ticks_};
      reply(std::span(r.data(), imu::gx1::encode_reply(imu::gx1::kCmdReadEeprom, w, r)));
    }
  }
  std::vector<std::uint8_t> pending_;
  std::map<std::uint16_t, std::uint16_t> eeprom_;
  std::uint8_t command_ = imu::gx1::kCmdEulerAccelRate;
  std::uint16_t ticks_ = 4242;
};

// MIP: framed commands answered with ACK/NACK fields.
class MipEmulator : public EmulatorBase {
 public:
  static constexpr std::uint16_t kBaseRate = 1000;
  MipEmulator(PtyPair& pty, StreamFaults faults = {}, std::uint64_t seed = 2)
      : EmulatorBase(pty, faults, seed) {
    const std::uint8_t sets[] = {imu::mip::kSetBase, imu::mip::kSet3dm};
    parser_.accept_sets(sets);
  }
  ~MipEmulator() override { stop(); }
  // Makes the device refuse one command with this error code.
  void refuse(std::uint8_t command, std::uint8_t code) {
    refused_command_ = command;
    refused_code_ = code;
  }
  std::vector<imu::mip::FormatEntry> format() const { return format_; }

 protected:
  void on_input(std::span<const std::uint8_t> bytes) override {
    parser_.feed(bytes, [&](const imu::mip::Packet& p, std::size_t) {
      record_command(p.bytes);
      p.for_each_field([&](const imu::mip::Field& f) { handle(p.descriptor_set, f); });
    });
  }
  std::size_t encode_sample(int i, std::span<std::uint8_t> out) override {
    const auto s = sample_state(i < 0 ? 0 : i);
    imu::mip::DeviceData d;
    d.accel_B_m_s2 = s.accel_B_m_s2;
    d.gyro_B_rad_s = s.gyro_B_rad_s;
    d.attitude_NB = s.attitude_NB;
    d.ticks = 0xFFFFFF00u + static_cast<std::uint32_t>((i < 0 ? 0 : i) * 625);  // 10 ms @ 16 µs
    return imu::mip::encode_imu_data(d, format_, out);
  }

 private:
  void handle(std::uint8_t set, const imu::mip::Field& f) {
    imu::mip::Buffer b;
    if (set == refused_set() && f.descriptor == refused_command_) {
      reply(std::span(b.data(), imu::mip::encode_ack(set, f.descriptor, refused_code_, b)));
      return;
    }
    if (set == imu::mip::kSetBase) {
      if (f.descriptor == imu::mip::kCmdSetIdle) {
        end_streaming();
      }
      reply(std::span(b.data(), imu::mip::encode_ack(set, f.descriptor, 0, b)));
      if (f.descriptor == imu::mip::kCmdResume) {
        begin_streaming();
      }
    } else if (set == imu::mip::kSet3dm && f.descriptor == imu::mip::kCmdGetImuBaseRate) {
      reply(std::span(b.data(), imu::mip::encode_base_rate_reply(kBaseRate, b)));
    } else if (set == imu::mip::kSet3dm && f.descriptor == imu::mip::kCmdImuMessageFormat) {
      format_.clear();
      const std::size_t count = f.data.size() >= 2 ? f.data[1] : 0;
      for (std::size_t k = 0; k < count && 4 + 3 * k < f.data.size() + 1; ++k) {
        format_.push_back({f.data[2 + 3 * k], imu::load_be16(&f.data[3 + 3 * k])});
      }
      reply(std::span(b.data(), imu::mip::encode_ack(set, f.descriptor, 0, b)));
    }
  }
  std::uint8_t refused_set() const {
    return refused_command_ == imu::mip::kCmdImuMessageFormat ||
                   refused_command_ == imu::mip::kCmdGetImuBaseRate
               ? imu::mip::kSet3dm
               : imu::mip::kSetBase;
  }
  imu::mip::Parser parser_;
  std::vector<imu::mip::FormatEntry> format_ = {{imu::mip::kFieldScaledAccel, 10},
                                                {imu::mip::kFieldScaledGyro, 10}};
  std::uint8_t refused_command_ = 0xFF;
  std::uint8_t refused_code_ = 0;
};

}  // namespace deckhand::testing
