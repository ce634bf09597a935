#pragma once
// The concrete stage adapters over drivers/: PpmSender as the pipeline's CommandSink, the V4L2
// camera as a FrameSource and the serial IMU reader as an ImuSource.
//
// Thread model: each adapter is thread-bound to the pipeline thread that calls it (see
// pipeline/stages.h); construction (which opens devices and allocates) is start-up only.
#include <memory>

#include "config/daemon_config.h"
#include "drivers/camera/v4l2_camera.h"
#include "drivers/can/can_range_link.h"
#include "drivers/imu/imu_reader.h"
#include "drivers/ppm/ppm_sender.h"
#include "drivers/serial/serial_link.h"
#include "pipeline/stages.h"
#include "rc/sbus_decoder.h"

namespace deckhand::wiring {

// Drives PpmSender::step() from the pipeline's dh-ppm thread (the sender's own thread is not
// started): the pipeline decides fresh/failsafe, the sender maps channels and emits.
class PpmSenderSink final : public pipeline::CommandSink {
 public:
  PpmSenderSink(std::unique_ptr<PpmEmitter> emitter, const PpmConfig& config);
  void emit(const pipeline::TimedCommand& command, std::int64_t frame_start_ns,
            std::int64_t now_ns) noexcept override;
  std::int64_t frame_period_ns() const noexcept override { return period_ns_; }
  const char* name() const noexcept override { return name_; }
  // For the tests and the shutdown report (after the PPM thread stopped).
  const PpmSenderStats& stats() const noexcept { return sender_.stats(); }

 private:
  PpmSender sender_;
  std::int64_t period_ns_;
  const char* name_;
};

class V4l2FrameSource final : public pipeline::FrameSource {
 public:
  // Throws std::runtime_error with the driver's explanation when the camera cannot start.
  explicit V4l2FrameSource(const camera::CaptureSettings& settings);
  ~V4l2FrameSource() override;
  pipeline::SourcePoll next(FrameRef& out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return "v4l2"; }
  std::size_t frames_held() const noexcept override;

 private:
  camera::V4l2Camera camera_;
};

class SerialImuSource final : public pipeline::ImuSource {
 public:
  explicit SerialImuSource(const imu::ImuConfig& config);
  std::size_t poll(std::span<est::ImuSample> out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return "serial-imu"; }

 private:
  imu::ImuReader reader_;
  imu::ImuDriver::SampleBuffer buffer_{};
};

// [can]: the DroneCAN node on SocketCAN; valid range readings become EKF range samples, the
// daemon's health goes into its NodeStatus.
class CanRangeSource final : public pipeline::RangeSource {
 public:
  // Throws std::runtime_error naming the interface when it cannot be opened.
  explicit CanRangeSource(const dronecan::CanConfig& config);
  std::size_t poll(std::span<est::RangeSample> out, const pipeline::LinkHealth& health,
                   int timeout_ms) noexcept override;
  const char* name() const noexcept override { return "dronecan"; }

 private:
  can::CanRangeLink link_;
};

// [pilot]: the pilot's receiver on a serial port (SBUS, 100000 8E2), reconnecting after an
// unplug; each decoded frame is handed on with its receive time.
class SbusPilotSource final : public pipeline::PilotSource {
 public:
  explicit SbusPilotSource(const flight::PilotConfig& config);
  bool poll(flight::PilotFrame& out, int timeout_ms) noexcept override;
  const char* name() const noexcept override { return "sbus"; }
  const SbusDecoderStats& decoder_stats() const noexcept { return decoder_.stats(); }

 private:
  serial::SerialLink link_;
  SbusDecoder decoder_;
  std::array<std::uint8_t, 128> buf_{};
};

}  // namespace deckhand::wiring
