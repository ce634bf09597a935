#pragma once
// V4L2 video capture: mmap streaming into the pipeline with no copy.
//
// start() opens the device (a node or a /dev/v4l/by-id link), negotiates pixel format, size,
// frame rate and exposure/gain, reports what the device granted, maps N kernel buffers and
// starts streaming. Each dequeued buffer is lent into the pipeline as a FrameRef of this
// camera's FramePool (the pool adopts the mmap'd memory) and goes back to the kernel when its
// last FrameRef is dropped, at the next call of next().
//
// After start() nothing allocates, locks or blocks on another thread, including an unplug and
// the reconnect that follows: the buffers are mapped into an address range reserved at start-up
// (MAP_FIXED), so a reconnected device's buffers land at the same addresses and the pool's
// FrameRefs stay valid without a new pool. Reconnect re-runs the whole negotiation and gives up
// on a device that now differs (it keeps retrying, since the right camera may come back).
//
// Events, not exceptions: next() waits for at most the stall timeout and returns what happened
// (a frame, a flagged-corrupt buffer, a stall, an unplug, a reconnect attempt); counters in
// stats(). Sequence gaps count as dropped frames (normalised against the first frame of each
// streaming session), driver timestamps are used when the driver marks them monotonic.
//
// Thread model: thread-bound to the capture thread (start, next, stop, stats); the FrameRefs it
// hands out may travel to and be dropped on any thread. Not copyable or movable: it owns a file
// descriptor, kernel buffers and an address range that FrameRefs point into.
#include <array>
#include <climits>
#include <cstdint>
#include <memory>

#include "core/frame_pool.h"
#include "core/log.h"
#include "drivers/camera/backoff.h"
#include "drivers/camera/capture_types.h"
#include "drivers/camera/formats.h"
#include "drivers/camera/sequence_tracker.h"
#include "drivers/camera/v4l2_io.h"

namespace deckhand::camera {

class V4l2Camera {
 public:
  static constexpr std::uint32_t kMaxBuffers = 32;

  explicit V4l2Camera(V4l2Io& io = kernel_v4l2_io()) noexcept;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;
  ~V4l2Camera();

  // Start-up (allocates: the pool, the messages). On failure the message names the device and
  // what it offers (formats, sizes, controls), and the camera stays closed.
  CameraStatus start(const CaptureSettings& settings);
  // One step of the capture loop; returns within about the stall timeout. Real-time safe.
  CaptureEvent next() noexcept;
  // Stops streaming and closes. Waits up to 1 s for outstanding FrameRefs (their memory is
  // unmapped afterwards), so drop them first.
  void stop() noexcept;

  bool streaming() const noexcept { return state_ == State::kStreaming; }
  // Set at start(); a reconnect keeps it (it re-negotiates exactly this).
  const GrantedFormat& granted() const noexcept { return granted_; }
  const CaptureStats& stats() const noexcept { return stats_; }
  // The pool frames come from (after a successful start()).
  FramePool* pool() noexcept { return pool_.get(); }
  // Buffers a FrameRef still holds (0 once every consumer let go).
  std::size_t frames_held() const noexcept { return pool_ ? pool_->held_count() : 0; }
  // Events worth a log line (stall begins, unplug, reconnect) go here; optional.
  void set_log(LogChannel* log) noexcept { log_ = log; }

 private:
  enum class State : std::uint8_t { kIdle, kStreaming, kGone };
  struct Failure {
    CameraErrc code = CameraErrc::kOk;
    int error_number = 0;
    const char* what = "";  // the step that failed (an ioctl name), static storage
  };
  // What start() needs to explain a failure; filled while the device is still open, in fixed
  // storage because reconnect attempts go through the same code.
  struct Detail {
    std::array<char, 32> driver{};
    std::array<char, 32> card{};
    std::array<char, 32> bus_info{};
    std::uint32_t device_caps = 0;
    std::uint32_t granted_fourcc = 0;
    std::uint32_t granted_width = 0;
    std::uint32_t granted_height = 0;
    std::array<std::array<std::uint32_t, 2>, 32> sizes{};  // discrete sizes of the format
    std::size_t size_count = 0;
    std::array<std::uint32_t, 6> stepwise{};  // min w, max w, step w, min h, max h, step h
    bool is_stepwise = false;
    std::array<std::array<char, 32>, 48> controls{};  // control names, for "no such control"
    std::size_t control_count = 0;
    bool control_is_gain = false;  // which control failed
    std::int64_t control_min = 0;
    std::int64_t control_max = 0;
  };

  Failure bring_up() noexcept;
  Failure negotiate_format() noexcept;
  Failure negotiate_rate() noexcept;
  Failure apply_controls() noexcept;
  Failure map_and_queue() noexcept;
  Failure set_control(std::uint32_t id, std::uint32_t auto_id, std::int32_t auto_manual_value,
                      std::int32_t value, std::int32_t* granted) noexcept;
  void collect_sizes() noexcept;
  void collect_controls() noexcept;
  std::string explain(const Failure& f) const;

  CaptureEvent stream_step() noexcept;
  CaptureEvent wait_for_device() noexcept;
  CaptureEvent enter_gone(int error_number) noexcept;
  int queue_buffer(std::uint32_t index) noexcept;
  int requeue_released() noexcept;
  void release_device() noexcept;
  bool drain_frames(std::int64_t deadline_ns) noexcept;

  V4l2Io& io_;
  CaptureSettings settings_;
  GrantedFormat granted_;
  State state_ = State::kIdle;
  int fd_ = -1;
  bool stream_on_ = false;
  std::array<char, PATH_MAX> path_{};  // resolved node of this session

  // Address range for kMaxBuffers slots, reserved once; buffers are mapped into it.
  std::uint8_t* reservation_ = nullptr;
  std::size_t reservation_bytes_ = 0;
  std::size_t slot_bytes_ = 0;
  std::uint32_t slot_count_ = 0;
  std::unique_ptr<FramePool> pool_;
  std::uint32_t buffer_count_ = 0;  // buffers of this streaming session (<= slot_count_)
  std::array<bool, kMaxBuffers> mapped_{};
  std::array<bool, kMaxBuffers> queued_{};
  std::uint32_t queued_count_ = 0;

  FormatOffer offer_;
  Detail detail_;
  SequenceTracker sequence_;
  Backoff backoff_{0, 0};
  CaptureStats stats_;
  std::int64_t last_timestamp_ns_ = 0;
  bool have_timestamp_ = false;
  bool stalled_ = false;
  int gone_error_ = 0;
  std::uint32_t attempts_ = 0;
  LogChannel* log_ = nullptr;
};

}  // namespace deckhand::camera
