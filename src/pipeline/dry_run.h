#pragma once
// The dry-run sources of `deckhand run --dry-run DUMP`: a raw dump (SPEC §5) played at its
// .ts.csv times as if a camera captured it now, and an IMU that is either the dump's .imu.csv
// on the same clock or a simulated hover (level, at rest: gyro 0, specific force (0, 0, −g)).
//
// Both map the dump's time axis onto CLOCK_MONOTONIC through one ReplayClock, so a frame and the
// IMU samples around it keep their relative timing. The frame source reads with pread(2) into a
// FramePool it owns (no stdio buffer, no lock) and sleeps on clock_nanosleep until each frame is
// due: its wait point, like poll() on a V4L2 device.
//
// Thread model: ReplayClock is thread-safe; each source is thread-bound to its pipeline thread
// after construction (construction allocates and reads the sidecars).
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/frame_pool.h"
#include "core/image.h"
#include "pipeline/stages.h"
#include "replay/input_error.h"

namespace deckhand::pipeline {

// dump time → CLOCK_MONOTONIC: the first caller of to_monotonic() fixes the origin at "now".
class ReplayClock {
 public:
  explicit ReplayClock(std::int64_t dump_origin_ns) noexcept : dump_origin_ns_(dump_origin_ns) {}
  std::int64_t to_monotonic(std::int64_t dump_t_ns) noexcept;
  std::int64_t dump_origin_ns() const noexcept { return dump_origin_ns_; }

 private:
  std::int64_t dump_origin_ns_;
  std::atomic<std::int64_t> base_ns_{0};
};

struct DumpInfo {
  std::string path;
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kGrey;
  double fps = 30.0;  // when there is no .ts.csv
};

class DumpFrameSource final : public FrameSource {
 public:
  // Opens the dump and reads DUMP.ts.csv when present. Throws std::runtime_error naming the
  // file (and byte offset / line) when the dump cannot be used at all; a torn last frame or a
  // bad sidecar row limits the frames played to the good prefix and is kept in warning().
  // `clock`: share another source's clock (a depth dump beside the main one); null: its own,
  // with the origin at this dump's first frame.
  DumpFrameSource(const DumpInfo& dump, std::size_t buffers = 6,
                  std::shared_ptr<ReplayClock> clock = nullptr);
  ~DumpFrameSource() override;
  DumpFrameSource(const DumpFrameSource&) = delete;
  DumpFrameSource& operator=(const DumpFrameSource&) = delete;

  SourcePoll next(FrameRef& out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return "dump"; }
  std::size_t frames_held() const noexcept override { return pool_.held_count(); }

  std::uint64_t frame_count() const noexcept { return frames_; }
  std::int64_t dump_origin_ns() const noexcept { return stamps_.empty() ? 0 : stamps_[0]; }
  const std::optional<replay::InputError>& warning() const noexcept { return warning_; }
  // The clock the IMU source must share.
  std::shared_ptr<ReplayClock> clock() const { return clock_; }
  std::uint64_t pool_exhausted() const noexcept { return pool_exhausted_; }

 private:
  DumpInfo dump_;
  std::size_t frame_bytes_;
  int fd_ = -1;
  std::uint64_t frames_ = 0;
  std::vector<std::int64_t> stamps_;  // dump time of each frame
  std::vector<std::uint64_t> sequence_;
  std::optional<replay::InputError> warning_;
  std::shared_ptr<ReplayClock> clock_;
  FramePool pool_;
  std::uint64_t next_ = 0;
  std::uint64_t pool_exhausted_ = 0;
};

class ReplayImuSource final : public ImuSource {
 public:
  // Simulated hover at `rate_hz`.
  ReplayImuSource(std::shared_ptr<ReplayClock> clock, double rate_hz);
  // The dump's .imu.csv (throws std::runtime_error naming the file:line of the first fault
  // when not even one sample is good; a later fault keeps the good prefix).
  ReplayImuSource(std::shared_ptr<ReplayClock> clock, const std::string& imu_csv_path);

  std::size_t poll(std::span<est::ImuSample> out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return simulated_ ? "simulated-hover" : "imu.csv"; }
  bool simulated() const noexcept { return simulated_; }
  const std::optional<replay::InputError>& warning() const noexcept { return warning_; }

 private:
  std::shared_ptr<ReplayClock> clock_;
  bool simulated_;
  std::int64_t period_ns_ = 0;
  std::uint64_t index_ = 0;
  std::vector<est::ImuSample> samples_;  // dump times (csv mode)
  std::optional<replay::InputError> warning_;
};

}  // namespace deckhand::pipeline
