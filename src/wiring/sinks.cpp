#include "wiring/sinks.h"

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <stdexcept>

#include "core/clock.h"
#include "drivers/camera/formats.h"
#include "drivers/ppm/make_emitter.h"
#include "wiring/sink_factory.h"

namespace deckhand::wiring {

PpmSenderSink::PpmSenderSink(std::unique_ptr<PpmEmitter> emitter, const PpmConfig& config)
    : sender_(std::move(emitter), config,
              static_cast<std::int64_t>(config.failsafe_timeout_ms) * kNsPerMs),
      period_ns_(sender_.emitter().frame_period_ns()),
      name_(sender_.emitter().name()) {}

void PpmSenderSink::emit(const pipeline::TimedCommand& command, std::int64_t frame_start_ns,
                         std::int64_t now_ns) noexcept {
  // Same thread writes and reads the sender's mailbox: it is only the hand-over PpmSender
  // expects. An invalid command reaches it as "not valid", so its failsafe policy (hold the
  // failsafe frame, or send nothing) applies exactly as when the control loop stalls.
  TimedStickCommand& c = sender_.commands().writable();
  c.t_ns = command.t_ns;
  c.valid = command.valid;
  c.command = TransmitterInputs{};
  c.command.collective = command.command.collective;
  c.command.roll = command.command.roll;
  c.command.pitch = command.command.pitch;
  c.command.yaw = command.command.yaw;
  c.command.armed = true;  // only a flying command is valid; invalid ones become the failsafe
  sender_.commands().publish_written();
  sender_.step(frame_start_ns, now_ns);
}

V4l2FrameSource::V4l2FrameSource(const camera::CaptureSettings& settings) {
  const camera::CameraStatus st = camera_.start(settings);
  if (!st.ok()) {
    throw std::runtime_error(st.message);
  }
}

V4l2FrameSource::~V4l2FrameSource() {
  camera_.stop();
}

std::size_t V4l2FrameSource::frames_held() const noexcept {
  return camera_.frames_held();
}

pipeline::SourcePoll V4l2FrameSource::next(FrameRef& out, int /*timeout_ms*/) noexcept {
  // The camera's own wait is bounded by its stall timeout ([camera].stall_timeout_ms).
  camera::CaptureEvent ev = camera_.next();
  if (ev.kind == camera::CaptureEventKind::kFrame && ev.frame) {
    out = std::move(ev.frame);
    return pipeline::SourcePoll::kFrame;
  }
  return pipeline::SourcePoll::kNone;
}

SerialImuSource::SerialImuSource(const imu::ImuConfig& config)
    : reader_(config, imu::make_imu_driver(config)) {}

std::size_t SerialImuSource::poll(std::span<est::ImuSample> out, int timeout_ms) noexcept {
  const std::int64_t now = monotonic_ns();
  const std::size_t n = reader_.step(now, timeout_ms, buffer_);
  if (n == 0 && reader_.state() == imu::ReaderState::kDisconnected) {
    // The reader never sleeps by itself: wait for its next reconnect attempt (bounded).
    const std::int64_t until = std::min(reader_.wait_hint_ns(), now + timeout_ms * kNsPerMs);
    const timespec ts{static_cast<time_t>(until / kNsPerS), static_cast<long>(until % kNsPerS)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    return 0;
  }
  const std::size_t m = n < out.size() ? n : out.size();
  for (std::size_t i = 0; i < m; ++i) {
    out[i].t_ns = buffer_[i].t_ns;
    out[i].gyro_rad_s = buffer_[i].gyro_B_rad_s;
    out[i].accel_m_s2 = buffer_[i].accel_B_m_s2;
    out[i].has_attitude = buffer_[i].has_attitude;
    out[i].attitude = buffer_[i].attitude_NB;
  }
  return m;
}

}  // namespace deckhand::wiring

namespace deckhand::wiring {

std::unique_ptr<pipeline::CommandSink> make_ppm_sink(const PpmConfig& config, std::string* error) {
  std::unique_ptr<PpmEmitter> emitter = make_emitter(config, error);
  if (!emitter) {
    return nullptr;
  }
  return std::make_unique<PpmSenderSink>(std::move(emitter), config);
}

namespace {

camera::CaptureSettings capture_settings(const CameraConfig& c, PixelFormat format, int width,
                                         int height) {
  camera::CaptureSettings s;
  s.device = c.device;
  s.fourcc = camera::fourcc_of(format);
  s.width_px = width;
  s.height_px = height;
  s.fps = c.fps;
  s.buffers = c.buffers;
  s.exposure_us = c.exposure_us;
  s.gain = c.gain;
  s.stall_timeout_ns = c.stall_timeout_ms * kNsPerMs;
  s.reconnect_min_ns = c.reconnect_min_ms * kNsPerMs;
  s.reconnect_max_ns = c.reconnect_max_ms * kNsPerMs;
  return s;
}

}  // namespace

std::unique_ptr<pipeline::FrameSource> make_camera_source(const DaemonConfig& c,
                                                          const CameraFile& camera) {
  return std::make_unique<V4l2FrameSource>(capture_settings(
      c.camera, camera.model.pixel_format(), camera.model.width(), camera.model.height()));
}

std::unique_ptr<pipeline::RangeSource> make_range_source(const dronecan::CanConfig& config) {
  return std::make_unique<CanRangeSource>(config);
}

std::unique_ptr<pipeline::FrameSource> make_depth_source(const CameraConfig& config,
                                                         const DepthCamera& camera) {
  return std::make_unique<V4l2FrameSource>(
      capture_settings(config, camera.pixel_format(), camera.model.width(), camera.model.height()));
}

CanRangeSource::CanRangeSource(const dronecan::CanConfig& config) : link_(config) {
  const can::CanStatus s = link_.open(monotonic_ns());
  if (s != can::CanStatus::kOk) {
    throw std::runtime_error("[can] " + config.iface + ": " + can::to_string(s));
  }
}

std::size_t CanRangeSource::poll(std::span<est::RangeSample> out,
                                 const pipeline::LinkHealth& health, int timeout_ms) noexcept {
  dronecan::DaemonHealth h;
  h.initialising = health.initialising;
  h.imu_ok = health.imu_ok;
  h.vision_ok = health.vision_ok;
  h.failsafe = health.failsafe;
  link_.set_health(h);
  std::size_t n = 0;
  const std::int64_t deadline = monotonic_ns() + std::int64_t{timeout_ms} * kNsPerMs;
  while (n < out.size()) {
    const std::int64_t now = monotonic_ns();
    const int wait_ms =
        n == 0 ? static_cast<int>(std::max<std::int64_t>(0, deadline - now) / kNsPerMs) : 0;
    const can::CanLinkStep st = link_.step(now, wait_ms);
    if (st.event == can::CanLinkEvent::kRange) {
      out[n].t_ns = st.range.t_ns;
      out[n].distance_m = st.range.range_m;
      out[n].sigma_m = 0.0;  // the [ekf] default for the sensor
      ++n;
    } else if (st.event == can::CanLinkEvent::kNone && (n > 0 || now >= deadline)) {
      break;
    } else if (st.event == can::CanLinkEvent::kReceiveFailed) {
      // The interface is down: wait out the timeout (dh-can's wait point), then try again.
      if (n == 0 && now < deadline) {
        const timespec ts{static_cast<time_t>(deadline / kNsPerS),
                          static_cast<long>(deadline % kNsPerS)};
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        }
      }
      break;
    }
  }
  return n;
}

SbusPilotSource::SbusPilotSource(const flight::PilotConfig& config)
    : link_(config.device, serial::SerialSettings::sbus()) {}

bool SbusPilotSource::poll(flight::PilotFrame& out, int timeout_ms) noexcept {
  const std::int64_t now = monotonic_ns();
  if (link_.service(now) != serial::LinkState::kConnected) {
    // Unplugged: wait for the next attempt (bounded by the timeout), the thread's wait point.
    const std::int64_t until =
        std::min(link_.next_attempt_ns(), now + std::int64_t{timeout_ms} * kNsPerMs);
    const timespec ts{static_cast<time_t>(until / kNsPerS), static_cast<long>(until % kNsPerS)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    return false;
  }
  const serial::IoResult r = link_.read(buf_, timeout_ms, now);
  if (!r.ok() || r.bytes == 0) {
    return false;
  }
  const std::int64_t t = monotonic_ns();
  bool got = false;
  decoder_.feed(std::span<const std::uint8_t>(buf_.data(), r.bytes), [&](const SbusChannels& c) {
    out.t_ns = t;
    out.failsafe = c.failsafe();
    out.count = kSbusChannels;
    for (int i = 0; i < kSbusChannels; ++i) {
      out.width_us[static_cast<std::size_t>(i)] = c.width_us(i);
    }
    got = true;
  });
  return got;
}

std::unique_ptr<pipeline::PilotSource> make_pilot_source(const flight::PilotConfig& config) {
  return std::make_unique<SbusPilotSource>(config);
}

std::unique_ptr<pipeline::ImuSource> make_imu_source(const imu::ImuConfig& config) {
  return std::make_unique<SerialImuSource>(config);
}

}  // namespace deckhand::wiring
