#include "telemetry/mavlink_decode.h"

#include "telemetry/mavlink.h"

namespace deckhand::telemetry {

Message decode(const Frame& f) noexcept {
  const auto p = f.payload;
  switch (f.msgid) {
    case Heartbeat::kInfo.id: return decode_as<Heartbeat>(p);
    case SysStatus::kInfo.id: return decode_as<SysStatus>(p);
    case Attitude::kInfo.id: return decode_as<Attitude>(p);
    case AttitudeQuaternion::kInfo.id: return decode_as<AttitudeQuaternion>(p);
    case HighresImu::kInfo.id: return decode_as<HighresImu>(p);
    case ScaledImu::kInfo.id:
    case kScaledImu2.id:
    case kScaledImu3.id: {
      ScaledImu m = decode_as<ScaledImu>(p);
      m.instance = f.msgid == ScaledImu::kInfo.id ? 0 : f.msgid == kScaledImu2.id ? 1 : 2;
      return m;
    }
    case LocalPositionNed::kInfo.id: return decode_as<LocalPositionNed>(p);
    case GlobalPositionInt::kInfo.id: return decode_as<GlobalPositionInt>(p);
    case DistanceSensor::kInfo.id: return decode_as<DistanceSensor>(p);
    case EkfStatusReport::kInfo.id: return decode_as<EkfStatusReport>(p);
    case StatusText::kInfo.id: return decode_as<StatusText>(p);
    case SimState::kInfo.id: return decode_as<SimState>(p);
    case CommandAck::kInfo.id: return decode_as<CommandAck>(p);
    case Timesync::kInfo.id: return decode_as<Timesync>(p);
    case ExtendedSysState::kInfo.id: return decode_as<ExtendedSysState>(p);
    case LandingTarget::kInfo.id: return decode_as<LandingTarget>(p);
    case CommandLong::kInfo.id: return decode_as<CommandLong>(p);
    case SetPositionTargetLocalNed::kInfo.id: return decode_as<SetPositionTargetLocalNed>(p);
    case ParamSet::kInfo.id: return decode_as<ParamSet>(p);
    default: return std::monostate{};
  }
}

}  // namespace deckhand::telemetry
