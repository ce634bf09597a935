#include "telemetry/mavlink_parser.h"

#include <algorithm>

namespace deckhand::telemetry {

namespace {

constexpr std::array<MessageInfo, 22> kKnown{Heartbeat::kInfo,
                                             SysStatus::kInfo,
                                             ParamSet::kInfo,
                                             ScaledImu::kInfo,
                                             Attitude::kInfo,
                                             AttitudeQuaternion::kInfo,
                                             LocalPositionNed::kInfo,
                                             GlobalPositionInt::kInfo,
                                             CommandLong::kInfo,
                                             CommandAck::kInfo,
                                             SetPositionTargetLocalNed::kInfo,
                                             HighresImu::kInfo,
                                             SimState::kInfo,
                                             Timesync::kInfo,
                                             kScaledImu2,
                                             kScaledImu3,
                                             DistanceSensor::kInfo,
                                             LandingTarget::kInfo,
                                             EkfStatusReport::kInfo,
                                             ExtendedSysState::kInfo,
                                             StatusText::kInfo,
                                             MessageInfo{2, 12, 137, "SYSTEM_TIME"}};

constexpr std::size_t kV1Header = 6;
constexpr std::size_t kV2Header = 10;

}  // namespace

const MessageInfo* message_info(std::uint32_t msgid) noexcept {
  for (const MessageInfo& m : kKnown) {
    if (m.id == msgid) {
      return &m;
    }
  }
  return nullptr;
}

void MavlinkParser::consume(std::size_t n) noexcept {
  n = std::min(n, n_);
  std::memmove(buf_.data(), buf_.data() + n, n_ - n);
  n_ -= n;
}

void MavlinkParser::drop_one() noexcept {
  ++stats_.skipped_bytes;
  consume(1);
}

MavlinkParser::Step MavlinkParser::step() noexcept {
  if (n_ == 0) {
    return Step::kNeedMore;
  }
  if (buf_[0] != kMagicV2 && buf_[0] != kMagicV1) {
    const auto* it = std::find_if(buf_.begin() + 1, buf_.begin() + static_cast<long>(n_),
                                  [](std::uint8_t b) { return b == kMagicV2 || b == kMagicV1; });
    const auto skip = static_cast<std::size_t>(it - buf_.begin());
    stats_.skipped_bytes += skip;
    consume(skip);
    return n_ == 0 ? Step::kNeedMore : Step::kAgain;
  }
  const bool v2 = buf_[0] == kMagicV2;
  const std::size_t header = v2 ? kV2Header : kV1Header;
  if (n_ < header) {
    return Step::kNeedMore;
  }
  const std::size_t len = buf_[1];
  std::uint8_t incompat = 0;
  std::uint32_t msgid = 0;
  if (v2) {
    incompat = buf_[2];
    if ((incompat & ~std::uint8_t{0x01}) != 0) {
      ++stats_.bad_flags;
      drop_one();
      return Step::kAgain;
    }
    msgid = static_cast<std::uint32_t>(buf_[7]) | (static_cast<std::uint32_t>(buf_[8]) << 8) |
            (static_cast<std::uint32_t>(buf_[9]) << 16);
  } else {
    msgid = buf_[5];
  }
  const bool is_signed = (incompat & 0x01) != 0;
  const std::size_t total = header + len + 2 + (is_signed ? kSignatureBytes : 0);
  if (n_ < total) {
    return Step::kNeedMore;
  }
  const MessageInfo* info = message_info(msgid);
  if (info == nullptr) {
    // Unknown (or a false start whose id is garbage): no checksum to prove it a frame, so it is
    // not trusted to say where the next one begins. Rescan from the next byte: a real frame of
    // a message deckhand does not read costs a scan, a false start costs nothing it hid.
    ++stats_.unknown;
    drop_one();
    return Step::kAgain;
  }
  std::uint16_t crc = crc_mcrf4xx(std::span<const std::uint8_t>(buf_.data() + 1, header - 1 + len));
  crc = crc_mcrf4xx(std::span<const std::uint8_t>(&info->crc_extra, 1), crc);
  const std::uint16_t wire = static_cast<std::uint16_t>(buf_[header + len]) |
                             static_cast<std::uint16_t>(buf_[header + len + 1] << 8);
  if (crc != wire) {
    ++stats_.crc_errors;
    drop_one();
    return Step::kAgain;
  }
  payload_.fill(0);
  std::memcpy(payload_.data(), buf_.data() + header, len);
  frame_.version = v2 ? 2 : 1;
  frame_.seq = buf_[v2 ? 4 : 2];
  frame_.sysid = buf_[v2 ? 5 : 3];
  frame_.compid = buf_[v2 ? 6 : 4];
  frame_.msgid = msgid;
  frame_.wire_length = static_cast<std::uint8_t>(len);
  frame_.is_signed = is_signed;
  frame_.payload =
      std::span<const std::uint8_t>(payload_.data(), std::max<std::size_t>(len, info->length));
  stats_.signed_frames += is_signed ? 1 : 0;
  ++stats_.frames;
  frame_total_ = total;
  return Step::kFrame;
}

}  // namespace deckhand::telemetry
