#pragma once
// DroneCAN (UAVCAN v0) on classic CAN: identifier layout, tail byte, transfer CRC and data type
// signatures. Sources, all public:
//   - identifier and tail byte layout, transfer CRC: the UAVCAN v0 specification (transport
//     layer), as summarised in PROTOCOLS.md;
//   - data type signatures: computed here from the DSDL text of the DroneCAN DSDL repository
//     (dronecan/DSDL: uavcan/protocol/341.NodeStatus.uavcan, uavcan/Timestamp.uavcan,
//     uavcan/CoarseOrientation.uavcan, uavcan/equipment/range_sensor/1050.Measurement.uavcan),
//     normalised as pyuavcan_v0 does (qualifier, type, name; constants and comments dropped),
//     CRC-64-WE, nested compound types folded in — and checked at compile time against the
//     signatures published in PROTOCOLS.md.
// Reentrant; constexpr where it helps the checks.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace deckhand::dronecan {

// ---- identifier (message frames) ----
//   bits 24–28 priority, 8–23 data type id, 7 service-not-message (0), 0–6 source node id.
struct MessageId {
  std::uint8_t priority = 16;  // 0 highest .. 31 lowest
  std::uint16_t data_type_id = 0;
  std::uint8_t source_node_id = 0;  // 1..127; 0 = anonymous
};
constexpr std::uint32_t encode_message_id(const MessageId& m) noexcept {
  return (static_cast<std::uint32_t>(m.priority & 0x1F) << 24) |
         (static_cast<std::uint32_t>(m.data_type_id) << 8) | (m.source_node_id & 0x7F);
}
constexpr bool is_service_frame(std::uint32_t id) noexcept {
  return (id & 0x80u) != 0;
}
constexpr MessageId decode_message_id(std::uint32_t id) noexcept {
  return {static_cast<std::uint8_t>((id >> 24) & 0x1F),
          static_cast<std::uint16_t>((id >> 8) & 0xFFFF), static_cast<std::uint8_t>(id & 0x7F)};
}

// ---- tail byte ----
struct Tail {
  bool start = false;
  bool end = false;
  bool toggle = false;
  std::uint8_t transfer_id = 0;  // 0..31
};
constexpr std::uint8_t encode_tail(const Tail& t) noexcept {
  return static_cast<std::uint8_t>((t.start ? 0x80 : 0) | (t.end ? 0x40 : 0) |
                                   (t.toggle ? 0x20 : 0) | (t.transfer_id & 0x1F));
}
constexpr Tail decode_tail(std::uint8_t b) noexcept {
  return {(b & 0x80) != 0, (b & 0x40) != 0, (b & 0x20) != 0, static_cast<std::uint8_t>(b & 0x1F)};
}

// ---- transfer CRC: CRC-16-CCITT-FALSE (poly 0x1021, init 0xFFFF) ----
constexpr std::uint16_t crc16_add(std::uint16_t crc, std::uint8_t byte) noexcept {
  crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(byte) << 8));
  for (int i = 0; i < 8; ++i) {
    crc = (crc & 0x8000) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                              : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}
constexpr std::uint16_t crc16_add(std::uint16_t crc, std::span<const std::uint8_t> bytes) noexcept {
  for (std::uint8_t b : bytes) {
    crc = crc16_add(crc, b);
  }
  return crc;
}
// The CRC of a multi-frame transfer starts with the data type signature, LSB first.
constexpr std::uint16_t transfer_crc_seed(std::uint64_t signature) noexcept {
  std::uint16_t crc = 0xFFFF;
  for (int i = 0; i < 8; ++i) {
    crc = crc16_add(crc, static_cast<std::uint8_t>(signature >> (8 * i)));
  }
  return crc;
}

// ---- data type signatures: CRC-64-WE over the normalised DSDL ----
class SignatureCrc {
 public:
  constexpr SignatureCrc() = default;
  constexpr explicit SignatureCrc(std::uint64_t extend_from) : crc_(extend_from ^ kMask) {}
  constexpr void add(std::string_view text) {
    for (char c : text) {
      add(static_cast<std::uint8_t>(c));
    }
  }
  constexpr void add(std::uint8_t byte) {
    crc_ ^= static_cast<std::uint64_t>(byte) << 56;
    for (int i = 0; i < 8; ++i) {
      crc_ = (crc_ & (std::uint64_t{1} << 63)) != 0 ? (crc_ << 1) ^ kPoly : crc_ << 1;
    }
  }
  constexpr void add_u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      add(static_cast<std::uint8_t>(v >> (8 * i)));
    }
  }
  constexpr std::uint64_t value() const { return crc_ ^ kMask; }

 private:
  static constexpr std::uint64_t kPoly = 0x42F0E1EBA9EA3693ull;
  static constexpr std::uint64_t kMask = ~std::uint64_t{0};
  std::uint64_t crc_ = kMask;
};

// Signature of a type from its normalised definition and its nested types' signatures (in
// field order), as pyuavcan_v0 computes it.
constexpr std::uint64_t data_type_signature(std::string_view normalized,
                                            std::span<const std::uint64_t> nested = {}) {
  SignatureCrc dsdl;
  dsdl.add(normalized);
  SignatureCrc sig(dsdl.value());
  for (std::uint64_t n : nested) {
    const std::uint64_t so_far = sig.value();
    sig.add_u64(n);
    sig.add_u64(so_far);
  }
  return sig.value();
}

// Normalised DSDL (see the source list above).
inline constexpr std::string_view kNodeStatusDsdl =
    "uavcan.protocol.NodeStatus\n"
    "saturated uint32 uptime_sec\n"
    "saturated uint2 health\n"
    "saturated uint3 mode\n"
    "saturated uint3 sub_mode\n"
    "saturated uint16 vendor_specific_status_code";
inline constexpr std::string_view kTimestampDsdl = "uavcan.Timestamp\ntruncated uint56 usec";
inline constexpr std::string_view kCoarseOrientationDsdl =
    "uavcan.CoarseOrientation\n"
    "saturated int5[3] fixed_axis_roll_pitch_yaw\n"
    "saturated bool orientation_defined";
inline constexpr std::string_view kRangeMeasurementDsdl =
    "uavcan.equipment.range_sensor.Measurement\n"
    "uavcan.Timestamp timestamp\n"
    "saturated uint8 sensor_id\n"
    "uavcan.CoarseOrientation beam_orientation_in_body_frame\n"
    "saturated float16 field_of_view\n"
    "saturated uint5 sensor_type\n"
    "saturated uint3 reading_type\n"
    "saturated float16 range";

inline constexpr std::uint16_t kNodeStatusId = 341;
inline constexpr std::uint16_t kRangeMeasurementId = 1050;
inline constexpr std::uint64_t kNodeStatusSignature = data_type_signature(kNodeStatusDsdl);
inline constexpr std::uint64_t kTimestampSignature = data_type_signature(kTimestampDsdl);
inline constexpr std::uint64_t kCoarseOrientationSignature =
    data_type_signature(kCoarseOrientationDsdl);
inline constexpr std::uint64_t kRangeNested[] = {kTimestampSignature, kCoarseOrientationSignature};
inline constexpr std::uint64_t kRangeMeasurementSignature =
    data_type_signature(kRangeMeasurementDsdl, kRangeNested);

// PROTOCOLS.md's published values, checked against our computation from the DSDL text.
static_assert(kNodeStatusSignature == 0x0F0868D0C1A7C6F1ull);
static_assert(kRangeMeasurementSignature == 0x68FFFE70FC771952ull);
static_assert(transfer_crc_seed(0) != 0);

// IEEE 754 binary16 conversions (DSDL float16), round-to-nearest-even, saturating to ±inf.
std::uint16_t float_to_half(float value) noexcept;
float half_to_float(std::uint16_t half) noexcept;

}  // namespace deckhand::dronecan
