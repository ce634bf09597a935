#pragma once
// MIP (3DM-GX3/GX4/GX5) over a serial port. Start-up: ping → set idle → get IMU base rate →
// IMU message format (mip::kStreamFields in imu/stream_sample.h — accel, gyro, quaternion, Euler,
// internal timestamp — decimated to the configured rate) → resume. Thread-bound.
#include "drivers/imu/imu_driver.h"
#include "imu/mip_protocol.h"

namespace deckhand::imu {

class MipDriver final : public ImuDriver {
 public:
  explicit MipDriver(const ImuConfig& config);
  StartupReport start(serial::SerialPort& port) override;
  std::size_t poll(serial::SerialPort& port, int timeout_ms, SampleBuffer& out,
                   serial::IoResult& io) noexcept override;
  ImuStats stats() const noexcept override;

 private:
  // Sends a command and waits for its ACK/NACK; `reply` gets the reply packet's fields that
  // matter (the base rate).
  ImuStatus transact(serial::SerialPort& port, std::span<const std::uint8_t> cmd, std::uint8_t set,
                     std::uint8_t command, int& nack, std::uint16_t* rate);

  // Bytes that followed the last start-up reply in the same read: the first streamed data,
  // handed to the first poll() so no sample is lost.
  std::array<std::uint8_t, kReadBytes> leftover_{};
  std::size_t leftover_len_ = 0;
  std::int64_t leftover_t_read_ns_ = 0;
  ImuConfig config_;
  mip::Parser parser_;
  mip::DecodeStats decode_stats_;
  DeviceClock clock_;
  detail::ArrivalEstimator arrival_;
  ImuStats stats_;
};

}  // namespace deckhand::imu
