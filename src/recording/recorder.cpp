#include "recording/recorder.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "core/log.h"
#include "core/spsc_ring.h"

namespace deckhand::recording {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) {
      std::fclose(f);
    }
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open_or_throw(const std::string& path) {
  File f(std::fopen(path.c_str(), "wb"));
  if (!f) {
    throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  }
  return f;
}

// One queued frame: a borrowed pool buffer (ref) or one of the recorder's copy buffers (slot).
struct FrameItem {
  FrameRef ref;
  std::int32_t slot = -1;
  std::uint64_t sequence = 0;
  std::int64_t t_ns = 0;
};

}  // namespace

struct Recorder::Impl {
  RecorderSettings settings;
  std::size_t frame_bytes = 0;
  File dump, ts, imu;
  std::string dump_path;
  SpscRing<FrameItem, kFrameQueue> frames;
  SpscRing<RecorderImuSample, kImuQueue> imu_ring;
  // Copy buffers: free slot numbers travel writer → producer through their own ring.
  std::unique_ptr<std::uint8_t[]> copy_memory;
  SpscRing<std::int32_t, kFrameQueue> free_slots;
  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> frames_written{0}, frames_dropped{0}, frames_rejected{0};
  std::atomic<std::uint64_t> imu_written{0}, imu_dropped{0}, syncs{0}, bytes_written{0};
  mutable std::mutex error_mutex;  // writer and stats readers only, never a producer
  std::optional<std::string> error;
  std::atomic<bool> failed{false};

  void fail(const std::string& what) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (!error) {
      error = what;
      log_now(LogLevel::kError, "recorder: " + what);
    }
    failed.store(true, std::memory_order_release);
  }
};

Recorder::Recorder(RecorderSettings settings) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.settings = std::move(settings);
  const RecorderSettings& s = m.settings;
  if (s.width <= 0 || s.height <= 0) {
    throw std::runtime_error("recorder: frame size " + std::to_string(s.width) + "x" +
                             std::to_string(s.height) + " is not valid");
  }
  m.frame_bytes = frame_bytes(s.format, s.width, s.height);
  std::error_code ec;
  std::filesystem::create_directories(s.out_dir, ec);
  if (ec) {
    throw std::runtime_error(s.out_dir + ": cannot create directory: " + ec.message());
  }
  dump_path_ = s.out_dir + "/" + s.name;
  m.dump_path = dump_path_;
  m.dump = open_or_throw(dump_path_);
  m.ts = open_or_throw(dump_path_ + ".ts.csv");
  m.imu = open_or_throw(dump_path_ + ".imu.csv");
  {
    File cfg = open_or_throw(dump_path_ + ".config.toml");
    if (std::fwrite(s.config_text.data(), 1, s.config_text.size(), cfg.get()) !=
            s.config_text.size() ||
        std::fflush(cfg.get()) != 0 || ::fdatasync(fileno(cfg.get())) != 0) {
      throw std::runtime_error(dump_path_ + ".config.toml: write failed: " + std::strerror(errno));
    }
  }
  std::fputs("frame,t_ns\n", m.ts.get());
  std::fputs("t_ns,gx,gy,gz,ax,ay,az\n", m.imu.get());
  const int copies = std::clamp(s.copy_buffers, 0, static_cast<int>(kFrameQueue));
  if (copies > 0) {
    m.copy_memory =
        std::make_unique<std::uint8_t[]>(m.frame_bytes * static_cast<std::size_t>(copies));
    for (int i = 0; i < copies; ++i) {
      m.free_slots.try_push(i);
    }
  }
  writer_ = std::thread([this] { writer_loop(); });
}

Recorder::~Recorder() {
  stop();
}

bool Recorder::push_frame(const FrameRef& frame) noexcept {
  Impl& m = *impl_;
  if (!frame) {
    m.frames_rejected.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const FrameInfo& info = frame.info();
  if (info.format != m.settings.format || info.width != m.settings.width ||
      info.height != m.settings.height || m.failed.load(std::memory_order_relaxed)) {
    m.frames_rejected.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  if (!m.frames.try_emplace(FrameItem{frame, -1, info.sequence, info.t_capture_ns})) {
    m.frames_dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return true;
}

bool Recorder::push_frame(const ImageView& image, std::uint64_t sequence,
                          std::int64_t t_ns) noexcept {
  Impl& m = *impl_;
  if (!image.valid() || image.format != m.settings.format || image.width != m.settings.width ||
      image.height != m.settings.height || m.failed.load(std::memory_order_relaxed)) {
    m.frames_rejected.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::int32_t slot = -1;
  if (!m.free_slots.try_pop(slot)) {
    m.frames_dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::uint8_t* dst = m.copy_memory.get() + static_cast<std::size_t>(slot) * m.frame_bytes;
  const std::size_t row_bytes =
      bytes_per_pixel(image.format) * static_cast<std::size_t>(image.width);
  for (int y = 0; y < image.height; ++y) {
    std::memcpy(dst + static_cast<std::size_t>(y) * row_bytes, image.row(y), row_bytes);
  }
  // The slot came from free_slots, and there are never more slots than ring places.
  m.frames.try_emplace(FrameItem{FrameRef{}, slot, sequence, t_ns});
  return true;
}

bool Recorder::push_imu(const RecorderImuSample& sample) noexcept {
  Impl& m = *impl_;
  if (!m.imu_ring.try_push(sample)) {
    m.imu_dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return true;
}

void Recorder::writer_loop() {
  Impl& m = *impl_;
  using Clock = std::chrono::steady_clock;
  auto last_sync = Clock::now();
  auto last_report = Clock::now();
  std::uint64_t reported_frame_drops = 0, reported_imu_drops = 0;
  char line[256];
  auto sync_all = [&] {
    for (std::FILE* f : {m.dump.get(), m.ts.get(), m.imu.get()}) {
      // EINVAL: a pipe or device (nothing to sync), not a failure.
      if (std::fflush(f) != 0 || (::fdatasync(fileno(f)) != 0 && errno != EINVAL)) {
        m.fail(m.dump_path + ": sync failed: " + std::strerror(errno));
        return;
      }
    }
    m.syncs.fetch_add(1, std::memory_order_relaxed);
  };
  for (;;) {
    // Read the flag before draining: everything pushed before stop() is then written.
    const bool last_round = m.stopping.load(std::memory_order_acquire);
    bool worked = false;
    while (FrameItem* it = m.frames.front()) {
      worked = true;
      const std::uint8_t* data =
          it->slot >= 0 ? m.copy_memory.get() + static_cast<std::size_t>(it->slot) * m.frame_bytes
                        : it->ref.bytes().data();
      const bool ok = !m.failed.load(std::memory_order_relaxed) &&
                      std::fwrite(data, 1, m.frame_bytes, m.dump.get()) == m.frame_bytes;
      if (ok) {
        const int n = std::snprintf(line, sizeof line, "%llu,%lld\n",
                                    static_cast<unsigned long long>(it->sequence),
                                    static_cast<long long>(it->t_ns));
        if (std::fwrite(line, 1, static_cast<std::size_t>(n), m.ts.get()) !=
            static_cast<std::size_t>(n)) {
          m.fail(m.dump_path + ".ts.csv: write failed: " + std::strerror(errno));
        }
        m.frames_written.fetch_add(1, std::memory_order_relaxed);
        m.bytes_written.fetch_add(m.frame_bytes, std::memory_order_relaxed);
      } else {
        if (!m.failed.load(std::memory_order_relaxed)) {
          m.fail(m.dump_path + ": write failed: " + std::strerror(errno));
        }
        m.frames_rejected.fetch_add(1, std::memory_order_relaxed);
      }
      const std::int32_t slot = it->slot;
      m.frames.pop();  // drops the FrameRef: the pool buffer can go back to the camera
      if (slot >= 0) {
        m.free_slots.try_push(slot);
      }
    }
    RecorderImuSample s;
    while (m.imu_ring.try_pop(s)) {
      worked = true;
      const int n =
          std::snprintf(line, sizeof line, "%lld,%.9f,%.9f,%.9f,%.6f,%.6f,%.6f\n",
                        static_cast<long long>(s.t_ns), s.gyro_rad_s[0], s.gyro_rad_s[1],
                        s.gyro_rad_s[2], s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]);
      if (!m.failed.load(std::memory_order_relaxed)) {
        if (std::fwrite(line, 1, static_cast<std::size_t>(n), m.imu.get()) !=
            static_cast<std::size_t>(n)) {
          m.fail(m.dump_path + ".imu.csv: write failed: " + std::strerror(errno));
        } else {
          m.imu_written.fetch_add(1, std::memory_order_relaxed);
        }
      }
    }
    const auto now = Clock::now();
    if (now - last_sync >= std::chrono::milliseconds(m.settings.sync_interval_ms) &&
        !m.failed.load(std::memory_order_relaxed)) {
      sync_all();
      last_sync = now;
    }
    // Drops are never silent: each new batch is logged, at most once a second.
    if (now - last_report >= std::chrono::seconds(1) || last_round) {
      const std::uint64_t fd = m.frames_dropped.load(std::memory_order_relaxed);
      const std::uint64_t id = m.imu_dropped.load(std::memory_order_relaxed);
      if (fd != reported_frame_drops || id != reported_imu_drops) {
        log_now(LogLevel::kWarning,
                "recorder: queue full: " + std::to_string(fd - reported_frame_drops) +
                    " frames and " + std::to_string(id - reported_imu_drops) +
                    " IMU samples dropped (total " + std::to_string(fd) + " frames, " +
                    std::to_string(id) + " samples)");
        reported_frame_drops = fd;
        reported_imu_drops = id;
      }
      last_report = now;
    }
    if (last_round) {
      break;
    }
    if (!worked) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  if (!m.failed.load(std::memory_order_relaxed)) {
    sync_all();
  }
}

void Recorder::stop() {
  if (!writer_.joinable()) {
    return;
  }
  impl_->stopping.store(true, std::memory_order_release);
  writer_.join();
  impl_->dump.reset();
  impl_->ts.reset();
  impl_->imu.reset();
}

RecorderStats Recorder::stats() const noexcept {
  const Impl& m = *impl_;
  RecorderStats s;
  s.frames_written = m.frames_written.load(std::memory_order_relaxed);
  s.frames_dropped = m.frames_dropped.load(std::memory_order_relaxed);
  s.frames_rejected = m.frames_rejected.load(std::memory_order_relaxed);
  s.imu_written = m.imu_written.load(std::memory_order_relaxed);
  s.imu_dropped = m.imu_dropped.load(std::memory_order_relaxed);
  s.syncs = m.syncs.load(std::memory_order_relaxed);
  s.bytes_written = m.bytes_written.load(std::memory_order_relaxed);
  return s;
}

std::optional<std::string> Recorder::error() const {
  std::lock_guard<std::mutex> lock(impl_->error_mutex);
  return impl_->error;
}

}  // namespace deckhand::recording
