#pragma once
// 3DM-GX1 over a serial port. Start-up: stop continuous mode (the unit may still be streaming
// from a previous session) and drain, read the gyro, accel and mag gain scales from EEPROM
// (addresses 130, 230, 232), then start continuous mode with 0x31 (or 0x0C). Thread-bound.
#include "drivers/imu/imu_driver.h"
#include "imu/gx1_protocol.h"

namespace deckhand::imu {

class Gx1Driver final : public ImuDriver {
 public:
  explicit Gx1Driver(const ImuConfig& config);
  StartupReport start(serial::SerialPort& port) override;
  std::size_t poll(serial::SerialPort& port, int timeout_ms, SampleBuffer& out,
                   serial::IoResult& io) noexcept override;
  ImuStats stats() const noexcept override;
  const gx1::Gains& gains() const noexcept { return gains_; }

 private:
  // Sends `cmd` and waits for a reply with header `reply`; retries. Returns the status.
  ImuStatus transact(serial::SerialPort& port, std::span<const std::uint8_t> cmd,
                     std::uint8_t reply, gx1::Packet& out);

  // Bytes that followed the last start-up reply in the same read: the first streamed data,
  // handed to the first poll() so no sample is lost.
  std::array<std::uint8_t, kReadBytes> leftover_{};
  std::size_t leftover_len_ = 0;
  std::int64_t leftover_t_read_ns_ = 0;
  ImuConfig config_;
  gx1::Parser parser_;
  gx1::Gains gains_;
  DeviceClock clock_;
  detail::ArrivalEstimator arrival_;
  ImuStats stats_;
};

}  // namespace deckhand::imu
