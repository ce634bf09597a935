#include "drivers/imu/imu_driver.h"

#include "drivers/imu/gx1_driver.h"
#include "drivers/imu/mip_driver.h"

namespace deckhand::imu {

const char* to_string(ImuStatus s) noexcept {
  switch (s) {
    case ImuStatus::kOk: return "ok";
    case ImuStatus::kNoReply: return "no reply";
    case ImuStatus::kNack: return "command refused (NACK)";
    case ImuStatus::kBadReply: return "implausible reply";
    case ImuStatus::kDisconnected: return "disconnected";
    case ImuStatus::kPortError: return "port error";
  }
  return "?";
}

std::unique_ptr<ImuDriver> make_imu_driver(const ImuConfig& config) {
  switch (config.protocol) {
    case ImuProtocol::kGx1: return std::make_unique<Gx1Driver>(config);
    case ImuProtocol::kMip: return std::make_unique<MipDriver>(config);
    case ImuProtocol::kNone:
    case ImuProtocol::kMavlink: return nullptr;  // companion mode: the autopilot link
  }
  return nullptr;
}

}  // namespace deckhand::imu
