#include "pipeline/dry_run.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "core/clock.h"
#include "replay/sidecars.h"

namespace deckhand::pipeline {
namespace {

// Frames are due this long after the clock's origin is fixed, so the first one is not late.
constexpr std::int64_t kStartLeadNs = 50 * kNsPerMs;
constexpr double kGravity = 9.80665;

void sleep_until(std::int64_t t_ns) noexcept {
  const timespec ts{static_cast<time_t>(t_ns / kNsPerS), static_cast<long>(t_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace

std::int64_t ReplayClock::to_monotonic(std::int64_t dump_t_ns) noexcept {
  std::int64_t base = base_ns_.load(std::memory_order_acquire);
  if (base == 0) {
    std::int64_t mine = monotonic_ns() + kStartLeadNs;
    if (base_ns_.compare_exchange_strong(base, mine, std::memory_order_acq_rel)) {
      base = mine;
    }
  }
  return base + (dump_t_ns - dump_origin_ns_);
}

DumpFrameSource::DumpFrameSource(const DumpInfo& dump, std::size_t buffers,
                                 std::shared_ptr<ReplayClock> clock)
    : dump_(dump),
      frame_bytes_(frame_bytes(dump.format, dump.width, dump.height)),
      pool_(buffers, frame_bytes(dump.format, dump.width, dump.height)) {
  if (frame_bytes_ == 0) {
    throw std::runtime_error(dump_.path + ": frame size is zero (camera file size/format)");
  }
  fd_ = ::open(dump_.path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error(dump_.path + ": cannot open: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    throw std::runtime_error(dump_.path + ": cannot stat: " + std::strerror(errno));
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  frames_ = size / frame_bytes_;
  if (frames_ == 0) {
    throw std::runtime_error(dump_.path + ": no complete frame of " + std::to_string(frame_bytes_) +
                             " bytes");
  }
  if (size % frame_bytes_ != 0) {
    warning_ = replay::InputError{dump_.path, 0, static_cast<std::int64_t>(frames_ * frame_bytes_),
                                  "trailing partial frame ignored"};
  }
  const std::string ts_path = dump_.path + ".ts.csv";
  if (exists(ts_path)) {
    replay::TimestampFile ts = replay::read_timestamps(ts_path);
    if (ts.rows.empty()) {
      throw std::runtime_error(ts.error ? ts.error->text() : ts_path + ": no rows");
    }
    if (ts.error) {
      warning_ = ts.error;
    }
    frames_ = std::min<std::uint64_t>(frames_, ts.rows.size());
    for (std::uint64_t i = 0; i < frames_; ++i) {
      stamps_.push_back(ts.rows[i].t_ns);
      sequence_.push_back(ts.rows[i].frame);
    }
  } else {
    const double fps = dump_.fps > 0 ? dump_.fps : 30.0;
    for (std::uint64_t i = 0; i < frames_; ++i) {
      stamps_.push_back(
          static_cast<std::int64_t>(std::llround(static_cast<double>(i) * 1e9 / fps)));
      sequence_.push_back(i);
    }
  }
  clock_ = clock ? std::move(clock) : std::make_shared<ReplayClock>(stamps_.front());
}

DumpFrameSource::~DumpFrameSource() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

SourcePoll DumpFrameSource::next(FrameRef& out, int timeout_ms) noexcept {
  pool_.reclaim([](std::uint32_t) {});
  if (next_ >= frames_) {
    return SourcePoll::kEnd;
  }
  const std::int64_t due = clock_->to_monotonic(stamps_[next_]);
  const std::int64_t limit = monotonic_ns() + timeout_ms * kNsPerMs;
  if (due > limit) {
    sleep_until(limit);
    return SourcePoll::kNone;
  }
  sleep_until(due);
  const std::optional<std::uint32_t> slot = pool_.try_claim();
  const std::uint64_t index = next_++;
  if (!slot) {
    ++pool_exhausted_;  // every buffer still in the pipeline: the frame is dropped, as V4L2 would
    return SourcePoll::kNone;
  }
  const std::span<std::uint8_t> mem = pool_.writable(*slot);
  std::size_t done = 0;
  const auto offset = static_cast<off_t>(index * frame_bytes_);
  while (done < frame_bytes_) {
    const ssize_t n =
        ::pread(fd_, mem.data() + done, frame_bytes_ - done, offset + static_cast<off_t>(done));
    if (n <= 0) {
      if (n < 0 && errno == EINTR) {
        continue;
      }
      frames_ = index;  // the file shrank under us: end here
      return SourcePoll::kEnd;
    }
    done += static_cast<std::size_t>(n);
  }
  FrameInfo& info = pool_.writable_info(*slot);
  info.t_capture_ns = due;
  info.sequence = sequence_[index];
  info.width = dump_.width;
  info.height = dump_.height;
  info.stride_bytes = frame_bytes_ / static_cast<std::size_t>(dump_.height);
  info.used_bytes = frame_bytes_;
  info.format = dump_.format;
  out = pool_.lend(*slot);
  return SourcePoll::kFrame;
}

ReplayImuSource::ReplayImuSource(std::shared_ptr<ReplayClock> clock, double rate_hz)
    : clock_(std::move(clock)),
      simulated_(true),
      period_ns_(static_cast<std::int64_t>(1e9 / (rate_hz > 0 ? rate_hz : 200.0))) {}

ReplayImuSource::ReplayImuSource(std::shared_ptr<ReplayClock> clock, const std::string& path)
    : clock_(std::move(clock)), simulated_(false) {
  replay::ImuFile f = replay::read_imu(path);
  if (f.samples.empty()) {
    throw std::runtime_error(f.error ? f.error->text() : path + ": no samples");
  }
  warning_ = f.error;
  samples_.reserve(f.samples.size());
  for (const replay::ImuSample& s : f.samples) {
    samples_.push_back(est::ImuSample{s.t_ns, s.gyro_rad_s, s.accel_m_s2, false, {}});
  }
}

std::size_t ReplayImuSource::poll(std::span<est::ImuSample> out, int timeout_ms) noexcept {
  const std::int64_t limit = monotonic_ns() + timeout_ms * kNsPerMs;
  std::size_t n = 0;
  while (n < out.size()) {
    std::int64_t due = 0;
    if (simulated_) {
      due = clock_->to_monotonic(clock_->dump_origin_ns() +
                                 static_cast<std::int64_t>(index_) * period_ns_);
    } else {
      if (index_ >= samples_.size()) {
        break;
      }
      due = clock_->to_monotonic(samples_[index_].t_ns);
    }
    if (due > limit || (n > 0 && due > monotonic_ns())) {
      break;  // hand over what is due; come back for the rest
    }
    sleep_until(due);
    if (simulated_) {
      out[n] = est::ImuSample{due, Vec3::Zero(), Vec3(0.0, 0.0, -kGravity), false, {}};
    } else {
      out[n] = samples_[index_];
      out[n].t_ns = due;
    }
    ++index_;
    ++n;
  }
  if (n == 0) {
    sleep_until(std::min(limit, monotonic_ns() + timeout_ms * kNsPerMs));
  }
  return n;
}

}  // namespace deckhand::pipeline
