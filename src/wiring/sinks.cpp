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

std::unique_ptr<pipeline::FrameSource> make_camera_source(const DaemonConfig& c,
                                                          const CameraFile& camera) {
  camera::CaptureSettings s;
  s.device = c.camera.device;
  s.fourcc = camera::fourcc_of(camera.model.pixel_format());
  s.width_px = camera.model.width();
  s.height_px = camera.model.height();
  s.fps = c.camera.fps;
  s.buffers = c.camera.buffers;
  s.exposure_us = c.camera.exposure_us;
  s.gain = c.camera.gain;
  s.stall_timeout_ns = c.camera.stall_timeout_ms * kNsPerMs;
  s.reconnect_min_ns = c.camera.reconnect_min_ms * kNsPerMs;
  s.reconnect_max_ns = c.camera.reconnect_max_ms * kNsPerMs;
  return std::make_unique<V4l2FrameSource>(s);
}

std::unique_ptr<pipeline::ImuSource> make_imu_source(const imu::ImuConfig& config) {
  return std::make_unique<SerialImuSource>(config);
}

}  // namespace deckhand::wiring
