#pragma once
// The MAVLink messages deckhand sends and reads (common.xml, minimal.xml and ArduPilot's
// ardupilotmega.xml for EKF_STATUS_REPORT), as value types in the message's own units, each with
// its id, full payload length and CRC_EXTRA (kInfo) and one field visitor that gives every
// field's payload offset and wire type. The encoder and the decoder both walk that one visitor,
// so the two can never disagree on a layout; tests/unit/telemetry checks the layouts against
// node-mavlink, which is generated from the XML independently.
//
// Value types; the visitors are reentrant.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace deckhand::telemetry {

// Message ids, payload lengths (with extensions) and CRC_EXTRA bytes.
struct MessageInfo {
  std::uint32_t id;
  std::uint8_t length;
  std::uint8_t crc_extra;
  const char* name = "";
};

// Reads or writes fields at payload offsets (telemetry/mavlink.cpp has the two).
// IO provides u8/i8/u16/i16/u32/i32/u64/i64/f32(offset, T&) and chars(offset, span).
#define DECKHAND_MAVLINK_MESSAGE(NAME, ID, LEN, CRC) \
  static constexpr MessageInfo kInfo{ID, LEN, CRC, NAME};

enum : std::uint8_t {
  kMavFrameLocalNed = 1,
  kMavFrameBodyFrd = 12,
  kMavFrameLocalFrd = 20,
};

// ---- sent and read ---------------------------------------------------------------------

// MAV_TYPE_ONBOARD_CONTROLLER (18), MAV_AUTOPILOT_INVALID (8), MAV_STATE_ACTIVE (4) by default.
struct Heartbeat {
  DECKHAND_MAVLINK_MESSAGE("HEARTBEAT", 0, 9, 50)
  std::uint32_t custom_mode = 0;  // deckhand: the FlightMode number; ArduCopter: its mode
  std::uint8_t type = 18;
  std::uint8_t autopilot = 8;
  std::uint8_t base_mode = 0;      // bit 7 (128): armed
  std::uint8_t system_status = 4;  // MAV_STATE
  std::uint8_t mavlink_version = 3;
  template <class IO>
  void fields(IO& io) {
    io.u32(0, custom_mode);
    io.u8(4, type);
    io.u8(5, autopilot);
    io.u8(6, base_mode);
    io.u8(7, system_status);
    io.u8(8, mavlink_version);
  }
};

struct Attitude {
  DECKHAND_MAVLINK_MESSAGE("ATTITUDE", 30, 28, 39)
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0;                 // [rad]
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // [rad/s]
  template <class IO>
  void fields(IO& io) {
    io.u32(0, time_boot_ms);
    io.f32(4, roll);
    io.f32(8, pitch);
    io.f32(12, yaw);
    io.f32(16, rollspeed);
    io.f32(20, pitchspeed);
    io.f32(24, yawspeed);
  }
};

struct LocalPositionNed {
  DECKHAND_MAVLINK_MESSAGE("LOCAL_POSITION_NED", 32, 28, 185)
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;     // [m]
  float vx = 0, vy = 0, vz = 0;  // [m/s]
  template <class IO>
  void fields(IO& io) {
    io.u32(0, time_boot_ms);
    io.f32(4, x);
    io.f32(8, y);
    io.f32(12, z);
    io.f32(16, vx);
    io.f32(20, vy);
    io.f32(24, vz);
  }
};

// MAV_SEVERITY: 0 emergency ... 4 warning, 5 notice, 6 info, 7 debug.
struct StatusText {
  DECKHAND_MAVLINK_MESSAGE("STATUSTEXT", 253, 54, 83)
  std::uint8_t severity = 6;
  std::array<char, 50> text{};  // not necessarily NUL-terminated when 50 long
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;
  // Copies up to 50 characters.
  static StatusText make(std::uint8_t severity, std::string_view text);
  std::string_view view() const noexcept;  // up to the first NUL
  template <class IO>
  void fields(IO& io) {
    io.u8(0, severity);
    io.chars(1, text);
    io.u16(51, id);
    io.u8(53, chunk_seq);
  }
};

struct LandingTarget {
  DECKHAND_MAVLINK_MESSAGE("LANDING_TARGET", 149, 60, 200)
  std::uint64_t time_usec = 0;
  float angle_x = 0, angle_y = 0;  // [rad]
  float distance = 0;              // [m]
  float size_x = 0, size_y = 0;    // [rad]
  std::uint8_t target_num = 0;
  std::uint8_t frame = kMavFrameLocalNed;
  float x = 0, y = 0, z = 0;           // [m], in `frame`
  std::array<float, 4> q{1, 0, 0, 0};  // w x y z
  std::uint8_t type = 2;               // LANDING_TARGET_TYPE_VISION_FIDUCIAL
  std::uint8_t position_valid = 0;
  template <class IO>
  void fields(IO& io) {
    io.u64(0, time_usec);
    io.f32(8, angle_x);
    io.f32(12, angle_y);
    io.f32(16, distance);
    io.f32(20, size_x);
    io.f32(24, size_y);
    io.u8(28, target_num);
    io.u8(29, frame);
    io.f32(30, x);
    io.f32(34, y);
    io.f32(38, z);
    for (std::size_t i = 0; i < 4; ++i) {
      io.f32(42 + 4 * i, q[i]);
    }
    io.u8(58, type);
    io.u8(59, position_valid);
  }
};

// TIMESYNC both ways: a request has tc1 = 0 and ts1 = the sender's time; the answer carries
// tc1 = the answerer's time and ts1 copied back [ns].
struct Timesync {
  DECKHAND_MAVLINK_MESSAGE("TIMESYNC", 111, 18, 34)
  std::int64_t tc1 = 0;
  std::int64_t ts1 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  template <class IO>
  void fields(IO& io) {
    io.i64(0, tc1);
    io.i64(8, ts1);
    io.u8(16, target_system);
    io.u8(17, target_component);
  }
};

// ---- sent (commands to the autopilot) ----------------------------------------------------

struct CommandLong {
  DECKHAND_MAVLINK_MESSAGE("COMMAND_LONG", 76, 33, 152)
  std::array<float, 7> param{};
  std::uint16_t command = 0;
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::uint8_t confirmation = 0;
  template <class IO>
  void fields(IO& io) {
    for (std::size_t i = 0; i < 7; ++i) {
      io.f32(4 * i, param[i]);
    }
    io.u16(28, command);
    io.u8(30, target_system);
    io.u8(31, target_component);
    io.u8(32, confirmation);
  }
};

struct SetPositionTargetLocalNed {
  DECKHAND_MAVLINK_MESSAGE("SET_POSITION_TARGET_LOCAL_NED", 84, 53, 143)
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0, afx = 0, afy = 0, afz = 0;
  float yaw = 0, yaw_rate = 0;
  std::uint16_t type_mask = 0;
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::uint8_t coordinate_frame = kMavFrameLocalNed;
  template <class IO>
  void fields(IO& io) {
    io.u32(0, time_boot_ms);
    io.f32(4, x);
    io.f32(8, y);
    io.f32(12, z);
    io.f32(16, vx);
    io.f32(20, vy);
    io.f32(24, vz);
    io.f32(28, afx);
    io.f32(32, afy);
    io.f32(36, afz);
    io.f32(40, yaw);
    io.f32(44, yaw_rate);
    io.u16(48, type_mask);
    io.u8(50, target_system);
    io.u8(51, target_component);
    io.u8(52, coordinate_frame);
  }
};

struct ParamSet {
  DECKHAND_MAVLINK_MESSAGE("PARAM_SET", 23, 23, 168)
  float param_value = 0;
  std::uint8_t target_system = 1;
  std::uint8_t target_component = 1;
  std::array<char, 16> param_id{};
  std::uint8_t param_type = 9;  // MAV_PARAM_TYPE_REAL32
  template <class IO>
  void fields(IO& io) {
    io.f32(0, param_value);
    io.u8(4, target_system);
    io.u8(5, target_component);
    io.chars(6, param_id);
    io.u8(22, param_type);
  }
};

// ---- read (the autopilot's state) ---------------------------------------------------------

struct SysStatus {
  DECKHAND_MAVLINK_MESSAGE("SYS_STATUS", 1, 43, 124)
  std::uint32_t sensors_present = 0, sensors_enabled = 0, sensors_health = 0;
  std::uint16_t load = 0;             // [0.1 %]
  std::uint16_t voltage_battery = 0;  // [mV]
  std::int16_t current_battery = 0;   // [10 mA]
  std::uint16_t drop_rate_comm = 0, errors_comm = 0;
  std::array<std::uint16_t, 4> errors_count{};
  std::int8_t battery_remaining = 0;  // [%]
  std::uint32_t sensors_present_extended = 0, sensors_enabled_extended = 0,
                sensors_health_extended = 0;
  template <class IO>
  void fields(IO& io) {
    io.u32(0, sensors_present);
    io.u32(4, sensors_enabled);
    io.u32(8, sensors_health);
    io.u16(12, load);
    io.u16(14, voltage_battery);
    io.i16(16, current_battery);
    io.u16(18, drop_rate_comm);
    io.u16(20, errors_comm);
    for (std::size_t i = 0; i < 4; ++i) {
      io.u16(22 + 2 * i, errors_count[i]);
    }
    io.i8(30, battery_remaining);
    io.u32(31, sensors_present_extended);
    io.u32(35, sensors_enabled_extended);
    io.u32(39, sensors_health_extended);
  }
};

struct AttitudeQuaternion {
  DECKHAND_MAVLINK_MESSAGE("ATTITUDE_QUATERNION", 31, 48, 246)
  std::uint32_t time_boot_ms = 0;
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;  // w x y z
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 4> repr_offset_q{};
  template <class IO>
  void fields(IO& io) {
    io.u32(0, time_boot_ms);
    io.f32(4, q1);
    io.f32(8, q2);
    io.f32(12, q3);
    io.f32(16, q4);
    io.f32(20, rollspeed);
    io.f32(24, pitchspeed);
    io.f32(28, yawspeed);
    for (std::size_t i = 0; i < 4; ++i) {
      io.f32(32 + 4 * i, repr_offset_q[i]);
    }
  }
};

struct HighresImu {
  DECKHAND_MAVLINK_MESSAGE("HIGHRES_IMU", 105, 63, 93)
  std::uint64_t time_usec = 0;
  float xacc = 0, yacc = 0, zacc = 0;     // [m/s²]
  float xgyro = 0, ygyro = 0, zgyro = 0;  // [rad/s]
  float xmag = 0, ymag = 0, zmag = 0;     // [gauss]
  float abs_pressure = 0, diff_pressure = 0, pressure_alt = 0, temperature = 0;
  std::uint16_t fields_updated = 0;
  std::uint8_t id = 0;
  template <class IO>
  void fields(IO& io) {
    io.u64(0, time_usec);
    io.f32(8, xacc);
    io.f32(12, yacc);
    io.f32(16, zacc);
    io.f32(20, xgyro);
    io.f32(24, ygyro);
    io.f32(28, zgyro);
    io.f32(32, xmag);
    io.f32(36, ymag);
    io.f32(40, zmag);
    io.f32(44, abs_pressure);
    io.f32(48, diff_pressure);
    io.f32(52, pressure_alt);
    io.f32(56, temperature);
    io.u16(60, fields_updated);
    io.u8(62, id);
  }
};

// SCALED_IMU, SCALED_IMU2 and SCALED_IMU3 share this layout; `instance` says which (0..2).
struct ScaledImu {
  DECKHAND_MAVLINK_MESSAGE("SCALED_IMU", 26, 24, 170)
  std::uint8_t instance = 0;  // not on the wire
  std::uint32_t time_boot_ms = 0;
  std::int16_t xacc = 0, yacc = 0, zacc = 0;     // [mG]
  std::int16_t xgyro = 0, ygyro = 0, zgyro = 0;  // [mrad/s]
  std::int16_t xmag = 0, ymag = 0, zmag = 0;     // [mgauss]
  std::int16_t temperature = 0;                  // [0.01 °C]
  template <class IO>
  void fields(IO& io) {
    io.u32(0, time_boot_ms);
    io.i16(4, xacc);
    io.i16(6, yacc);
    io.i16(8, zacc);
    io.i16(10, xgyro);
    io.i16(12, ygyro);
    io.i16(14, zgyro);
    io.i16(16, xmag);
    io.i16(18, ymag);
    io.i16(20, zmag);
    io.i16(22, temperature);
  }
};
inline constexpr MessageInfo kScaledImu2{116, 24, 76, "SCALED_IMU2"};
inline constexpr MessageInfo kScaledImu3{129, 24, 46, "SCALED_IMU3"};

struct DistanceSensor {
  DECKHAND_MAVLINK_MESSAGE("DISTANCE_SENSOR", 132, 39, 85)
  std::uint32_t time_boot_ms = 0;
  std::uint16_t min_distance = 0, max_distance = 0, current_distance = 0;  // [cm]
  std::uint8_t type = 0, id = 0, orientation = 0, covariance = 0;          // orientation 25: down
  float horizontal_fov = 0, vertical_fov = 0;
  std::array<float, 4> quaternion{};
  std::uint8_t signal_quality = 0;
  template <class IO>
  void fields(IO& io) {
    io.u32(0, time_boot_ms);
    io.u16(4, min_distance);
    io.u16(6, max_distance);
    io.u16(8, current_distance);
    io.u8(10, type);
    io.u8(11, id);
    io.u8(12, orientation);
    io.u8(13, covariance);
    io.f32(14, horizontal_fov);
    io.f32(18, vertical_fov);
    for (std::size_t i = 0; i < 4; ++i) {
      io.f32(22 + 4 * i, quaternion[i]);
    }
    io.u8(38, signal_quality);
  }
};

// ardupilotmega.xml. flags: EKF_ATTITUDE 1, VELOCITY_HORIZ 2, VELOCITY_VERT 4, POS_HORIZ_REL 8,
// POS_HORIZ_ABS 16, POS_VERT_ABS 32, POS_VERT_AGL 64, CONST_POS_MODE 128, PRED_POS_HORIZ_REL
// 256, PRED_POS_HORIZ_ABS 512, UNINITIALIZED 1024, GPS_GLITCHING 32768.
struct EkfStatusReport {
  DECKHAND_MAVLINK_MESSAGE("EKF_STATUS_REPORT", 193, 26, 71)
  float velocity_variance = 0, pos_horiz_variance = 0, pos_vert_variance = 0;
  float compass_variance = 0, terrain_alt_variance = 0;
  std::uint16_t flags = 0;
  float airspeed_variance = 0;
  template <class IO>
  void fields(IO& io) {
    io.f32(0, velocity_variance);
    io.f32(4, pos_horiz_variance);
    io.f32(8, pos_vert_variance);
    io.f32(12, compass_variance);
    io.f32(16, terrain_alt_variance);
    io.u16(20, flags);
    io.f32(22, airspeed_variance);
  }
};

// The simulator's truth (SITL): attitude, body rates and accelerations, position, NED velocity.
struct SimState {
  DECKHAND_MAVLINK_MESSAGE("SIM_STATE", 108, 92, 32)
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;  // w x y z
  float roll = 0, pitch = 0, yaw = 0;    // [rad]
  float xacc = 0, yacc = 0, zacc = 0;    // [m/s²]
  float xgyro = 0, ygyro = 0, zgyro = 0;
  float lat = 0, lon = 0;  // [deg], float: ~1 m resolution (lat_int/lon_int are exact)
  float alt = 0;           // [m] AMSL
  float std_dev_horz = 0, std_dev_vert = 0;
  float vn = 0, ve = 0, vd = 0;           // [m/s]
  std::int32_t lat_int = 0, lon_int = 0;  // [1e-7 deg]
  template <class IO>
  void fields(IO& io) {
    io.f32(0, q1);
    io.f32(4, q2);
    io.f32(8, q3);
    io.f32(12, q4);
    io.f32(16, roll);
    io.f32(20, pitch);
    io.f32(24, yaw);
    io.f32(28, xacc);
    io.f32(32, yacc);
    io.f32(36, zacc);
    io.f32(40, xgyro);
    io.f32(44, ygyro);
    io.f32(48, zgyro);
    io.f32(52, lat);
    io.f32(56, lon);
    io.f32(60, alt);
    io.f32(64, std_dev_horz);
    io.f32(68, std_dev_vert);
    io.f32(72, vn);
    io.f32(76, ve);
    io.f32(80, vd);
    io.i32(84, lat_int);
    io.i32(88, lon_int);
  }
};

struct CommandAck {
  DECKHAND_MAVLINK_MESSAGE("COMMAND_ACK", 77, 10, 143)
  std::uint16_t command = 0;
  std::uint8_t result = 0;  // MAV_RESULT: 0 accepted, 1 temporarily rejected, 2 denied, ...
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0, target_component = 0;
  template <class IO>
  void fields(IO& io) {
    io.u16(0, command);
    io.u8(2, result);
    io.u8(3, progress);
    io.i32(4, result_param2);
    io.u8(8, target_system);
    io.u8(9, target_component);
  }
};

struct GlobalPositionInt {
  DECKHAND_MAVLINK_MESSAGE("GLOBAL_POSITION_INT", 33, 28, 104)
  std::uint32_t time_boot_ms = 0;
  std::int32_t lat = 0, lon = 0;           // [1e-7 deg]
  std::int32_t alt = 0, relative_alt = 0;  // [mm]
  std::int16_t vx = 0, vy = 0, vz = 0;     // [cm/s]
  std::uint16_t hdg = 0;                   // [cdeg]
  template <class IO>
  void fields(IO& io) {
    io.u32(0, time_boot_ms);
    io.i32(4, lat);
    io.i32(8, lon);
    io.i32(12, alt);
    io.i32(16, relative_alt);
    io.i16(20, vx);
    io.i16(22, vy);
    io.i16(24, vz);
    io.u16(26, hdg);
  }
};

// landed_state: 0 undefined, 1 on ground, 2 in air, 3 taking off, 4 landing.
struct ExtendedSysState {
  DECKHAND_MAVLINK_MESSAGE("EXTENDED_SYS_STATE", 245, 2, 130)
  std::uint8_t vtol_state = 0;
  std::uint8_t landed_state = 0;
  template <class IO>
  void fields(IO& io) {
    io.u8(0, vtol_state);
    io.u8(1, landed_state);
  }
};

#undef DECKHAND_MAVLINK_MESSAGE

inline constexpr MessageInfo kHeartbeat = Heartbeat::kInfo;
inline constexpr MessageInfo kAttitude = Attitude::kInfo;
inline constexpr MessageInfo kLocalPositionNed = LocalPositionNed::kInfo;
inline constexpr MessageInfo kLandingTarget = LandingTarget::kInfo;
inline constexpr MessageInfo kStatusText = StatusText::kInfo;

// MAV_CMD numbers deckhand uses.
enum : std::uint16_t {
  kCmdNavTakeoff = 22,
  kCmdDoSetMode = 176,
  kCmdComponentArmDisarm = 400,
  kCmdSetMessageInterval = 511,
};

}  // namespace deckhand::telemetry
