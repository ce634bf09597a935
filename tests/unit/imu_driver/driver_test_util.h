#pragma once
#include <gtest/gtest.h>

#include <vector>

#include "core/clock.h"
#include "drivers/imu/imu_driver.h"

namespace deckhand::imu {

// Polls until `want` samples arrived or the emulator finished and the line stayed quiet.
inline std::vector<ImuSample> collect(ImuDriver& d, serial::SerialPort& port, std::size_t want,
                                      int quiet_ms = 400) {
  std::vector<ImuSample> got;
  ImuDriver::SampleBuffer buf;
  const std::int64_t give_up = monotonic_ns() + 20 * kNsPerS;
  while (got.size() < want && monotonic_ns() < give_up) {
    serial::IoResult io;
    const std::size_t n = d.poll(port, quiet_ms, buf, io);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    if (io.status == serial::SerialStatus::kTimeout) {
      break;
    }
    EXPECT_TRUE(io.ok() || io.status == serial::SerialStatus::kTimeout)
        << serial::to_string(io.status);
  }
  return got;
}

}  // namespace deckhand::imu
