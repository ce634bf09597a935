#include "drivers/camera/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>

namespace deckhand::camera {
namespace {

void sleep_ns(std::int64_t ns) noexcept {
  if (ns <= 0) {
    return;
  }
  timespec ts{static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)};
  while (::clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
  }
}

// Replaces a buffer mapping by inaccessible anonymous memory in one step (MAP_FIXED), so the
// range stays ours and nothing else can be mapped there between unmap and remap.
// It can fail only when the kernel is out of memory for the mapping; the buffer's mapping then
// stays in place, which keeps that buffer alive but harms nothing (a reconnect maps over it).
void reserve(void* addr, std::size_t bytes) noexcept {
  (void)::mmap(addr, bytes, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED | MAP_NORESERVE, -1,
               0);
}

}  // namespace

V4l2Camera::V4l2Camera(V4l2Io& io) noexcept : io_(io) {}

V4l2Camera::~V4l2Camera() {
  stop();
  if (reservation_ != nullptr) {
    ::munmap(reservation_, reservation_bytes_);
  }
}

CameraStatus V4l2Camera::start(const CaptureSettings& settings) {
  stop();
  settings_ = settings;
  if (settings_.buffers < 2 || settings_.buffers > static_cast<int>(kMaxBuffers)) {
    return {CameraErrc::kBuffers, EINVAL,
            settings_.device + ": buffers must be 2.." + std::to_string(kMaxBuffers) + ", got " +
                std::to_string(settings_.buffers)};
  }
  if (settings_.width_px <= 0 || settings_.height_px <= 0) {
    return {CameraErrc::kSize, EINVAL, settings_.device + ": image size must be positive"};
  }
  // A new geometry needs a new reservation and pool (start-up only, so allocating is fine).
  if (pool_ != nullptr) {
    pool_.reset();
    ::munmap(reservation_, reservation_bytes_);
    reservation_ = nullptr;
    slot_count_ = 0;
  }
  backoff_ = Backoff(settings_.reconnect_min_ns, settings_.reconnect_max_ns);
  sequence_ = SequenceTracker();
  stats_ = CaptureStats();
  have_timestamp_ = false;
  stalled_ = false;
  attempts_ = 0;
  detail_ = Detail();

  const Failure f = bring_up();
  if (f.code != CameraErrc::kOk) {
    CameraStatus s{f.code, f.error_number, explain(f)};
    return s;
  }
  granted_.requested_device = settings_.device;
  granted_.device_path = path_.data();
  granted_.driver = detail_.driver.data();
  granted_.card = detail_.card.data();
  granted_.bus_info = detail_.bus_info.data();
  granted_.buffers = static_cast<int>(buffer_count_);
  state_ = State::kStreaming;
  return CameraStatus::success();
}

int V4l2Camera::queue_buffer(std::uint32_t index) noexcept {
  v4l2_buffer b{};
  b.index = index;
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  const int r = io_.ioctl(fd_, VIDIOC_QBUF, &b);
  if (r >= 0) {
    queued_[index] = true;
    ++queued_count_;
    pool_->mark_external(index);
  }
  return r;
}

int V4l2Camera::requeue_released() noexcept {
  int error = 0;
  pool_->reclaim([&](std::uint32_t index) {
    if (error == 0 && index < buffer_count_) {
      const int r = queue_buffer(index);
      if (r < 0) {
        error = r;
      }
    }
  });
  return error;
}

void V4l2Camera::release_device() noexcept {
  if (fd_ < 0) {
    return;
  }
  if (stream_on_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    io_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
    stream_on_ = false;
  }
  for (std::uint32_t i = 0; i < kMaxBuffers; ++i) {
    if (mapped_[i]) {
      reserve(reservation_ + i * slot_bytes_, slot_bytes_);
      mapped_[i] = false;
    }
    queued_[i] = false;
  }
  queued_count_ = 0;
  io_.close(fd_);
  fd_ = -1;
}

bool V4l2Camera::drain_frames(std::int64_t deadline_ns) noexcept {
  for (;;) {
    pool_->reclaim([](std::uint32_t) {});
    if (pool_->lent_count() == 0) {
      return true;
    }
    if (monotonic_ns() >= deadline_ns) {
      return false;
    }
    sleep_ns(kNsPerMs);
  }
}

void V4l2Camera::stop() noexcept {
  if (pool_ != nullptr && fd_ >= 0) {
    drain_frames(monotonic_ns() + kNsPerS);
  }
  release_device();
  state_ = State::kIdle;
}

CaptureEvent V4l2Camera::next() noexcept {
  switch (state_) {
    case State::kStreaming: return stream_step();
    case State::kGone: return wait_for_device();
    case State::kIdle: break;
  }
  CaptureEvent e;
  e.kind = CaptureEventKind::kStalled;
  e.error_number = EBADF;
  return e;
}

CaptureEvent V4l2Camera::enter_gone(int error_number) noexcept {
  state_ = State::kGone;
  gone_error_ = error_number;
  attempts_ = 0;
  ++stats_.disconnects;
  stalled_ = false;
  backoff_.reset();
  backoff_.schedule(monotonic_ns());
  if (log_ != nullptr) {
    log_->log(LogLevel::kWarning,
              "camera: device lost (errno {}); reconnecting, first try in {} ms", error_number,
              settings_.reconnect_min_ns / kNsPerMs);
  }
  CaptureEvent e;
  e.kind = CaptureEventKind::kDisconnected;
  e.error_number = error_number;
  return e;
}

CaptureEvent V4l2Camera::stream_step() noexcept {
  if (int r = requeue_released(); r < 0) {
    return enter_gone(-r);
  }
  const std::int64_t deadline = monotonic_ns() + settings_.stall_timeout_ns;
  for (;;) {
    const std::int64_t left_ns = deadline - monotonic_ns();
    const int timeout_ms = left_ns <= 0 ? 0 : static_cast<int>((left_ns + kNsPerMs - 1) / kNsPerMs);
    short revents = 0;
    const int p = io_.poll(fd_, POLLIN, timeout_ms, &revents);
    if (p == -EINTR) {
      continue;
    }
    if (p < 0) {
      return enter_gone(-p);
    }
    if (p == 0) {
      ++stats_.stalls;
      if (!stalled_ && log_ != nullptr) {
        log_->log(LogLevel::kWarning, "camera: stalled, no frame for {} ms",
                  settings_.stall_timeout_ns / kNsPerMs);
      }
      stalled_ = true;
      CaptureEvent e;
      e.kind = CaptureEventKind::kStalled;
      return e;
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    const int d = io_.ioctl(fd_, VIDIOC_DQBUF, &b);
    if (d == -EAGAIN) {
      // vb2 reports POLLERR for a queue in error; nothing to dequeue means reopen.
      if ((revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
        return enter_gone(EIO);
      }
      if (monotonic_ns() >= deadline) {
        ++stats_.stalls;
        stalled_ = true;
        CaptureEvent e;
        e.kind = CaptureEventKind::kStalled;
        return e;
      }
      continue;  // woken without a buffer: wait for the rest of the timeout
    }
    if (d < 0) {
      return enter_gone(-d);  // ENODEV on unplug; EIO and others also need a reopen
    }
    if (b.index >= buffer_count_ || !queued_[b.index]) {
      return enter_gone(EPROTO);  // the driver returned a buffer we never queued
    }
    queued_[b.index] = false;
    --queued_count_;
    const SequenceTracker::Step step = sequence_.observe(b.sequence);
    stats_.dropped += step.dropped;
    stats_.sequence_resets += step.restarted ? 1 : 0;
    CaptureEvent e;
    e.dropped = step.dropped;
    const bool error = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
    const bool short_frame = !error && b.bytesused < granted_.image_bytes;
    if (error || short_frame) {
      stats_.frame_errors += error ? 1 : 0;
      stats_.short_frames += short_frame ? 1 : 0;
      if (int r = queue_buffer(b.index); r < 0) {
        return enter_gone(-r);
      }
      e.kind = CaptureEventKind::kFrameError;
      return e;
    }
    std::int64_t t_ns;
    if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
      t_ns = static_cast<std::int64_t>(b.timestamp.tv_sec) * kNsPerS +
             static_cast<std::int64_t>(b.timestamp.tv_usec) * kNsPerUs;
    } else {
      t_ns = monotonic_ns();
      ++stats_.timestamp_fallbacks;
    }
    if (have_timestamp_ && t_ns <= last_timestamp_ns_) {
      ++stats_.timestamp_regressions;
    }
    have_timestamp_ = true;
    last_timestamp_ns_ = t_ns;
    if (queued_count_ == 0) {
      // Lending this one would leave the kernel no buffer to fill (and vb2 then reports
      // POLLERR): take back what the pipeline released, else give this frame back unseen.
      if (int r = requeue_released(); r < 0) {
        return enter_gone(-r);
      }
      if (queued_count_ == 0) {
        ++stats_.overruns;
        if (int r = queue_buffer(b.index); r < 0) {
          return enter_gone(-r);
        }
        e.kind = CaptureEventKind::kOverrun;
        return e;
      }
    }
    FrameInfo& info = pool_->writable_info(b.index);
    info.t_capture_ns = t_ns;
    info.sequence = step.index;
    info.width = granted_.width_px;
    info.height = granted_.height_px;
    info.stride_bytes = granted_.stride_bytes;
    info.used_bytes = granted_.image_bytes;
    info.format = granted_.format;
    ++stats_.frames;
    if (stalled_ && log_ != nullptr) {
      log_->log(LogLevel::kNotice, "camera: frames again after a stall (frame {})", step.index);
    }
    stalled_ = false;
    e.kind = CaptureEventKind::kFrame;
    e.frame = pool_->lend(b.index);
    return e;
  }
}

CaptureEvent V4l2Camera::wait_for_device() noexcept {
  CaptureEvent e;
  e.kind = CaptureEventKind::kReconnecting;
  e.error_number = gone_error_;
  e.attempts = attempts_;
  const std::int64_t now = monotonic_ns();
  if (fd_ >= 0) {
    // The pipeline may still be reading the old buffers: their mappings go only once it has
    // let go of every frame (it does within a frame period or two).
    if (!drain_frames(now + settings_.stall_timeout_ns)) {
      return e;
    }
    release_device();
  }
  if (!backoff_.due(monotonic_ns())) {
    const std::int64_t wake =
        std::min(backoff_.next_attempt_ns(), now + settings_.stall_timeout_ns);
    sleep_ns(wake - monotonic_ns());
    if (!backoff_.due(monotonic_ns())) {
      return e;
    }
  }
  ++attempts_;
  e.attempts = attempts_;
  const Failure f = bring_up();
  if (f.code == CameraErrc::kOk) {
    state_ = State::kStreaming;
    ++stats_.reconnects;
    backoff_.reset();
    if (log_ != nullptr) {
      log_->log(LogLevel::kNotice, "camera: reconnected after {} attempts", attempts_);
    }
    e.kind = CaptureEventKind::kReconnected;
    e.error_number = 0;
    return e;
  }
  ++stats_.reconnect_failures;
  gone_error_ = f.error_number;
  e.error_number = f.error_number;
  backoff_.schedule(monotonic_ns());
  return e;
}

}  // namespace deckhand::camera
