#pragma once
// The `deckhand imu` bench tool's work, outside the CLI so tests run it in-process: open the
// port, run the start-up dialogue, print samples as CSV
//   t_ns,gx,gy,gz,ax,ay,az,roll_deg,pitch_deg,yaw_deg
// (body FRD, rad/s and m/s² as SPEC §5's IMU sidecar; the device's own attitude in degrees,
// empty when it sends none). Not for the real-time path (it prints). Reentrant.
#include <cstdint>
#include <cstdio>
#include <string>

#include "imu/imu_config.h"

namespace deckhand::imu {

struct ImuCsvOptions {
  std::string device;
  ImuProtocol protocol = ImuProtocol::kGx1;
  std::uint32_t baud = 0;       // 0: the protocol's default (GX1 38400, MIP 115200)
  std::uint64_t count = 0;      // 0: until interrupted or the device goes quiet
  int quiet_timeout_ms = 3000;  // no sample for this long → exit 1
};

inline constexpr const char* kImuCsvHeader = "t_ns,gx,gy,gz,ax,ay,az,roll_deg,pitch_deg,yaw_deg";

// Exit status: 0 done, 1 device failed (no reply, went quiet, unplugged), 2 cannot open.
// Messages name the device and the failed step on `err`.
int stream_imu_csv(const ImuCsvOptions& options, std::FILE* out, std::FILE* err);

}  // namespace deckhand::imu
