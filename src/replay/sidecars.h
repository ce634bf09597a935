#pragma once
// The raw dump's sidecar files (SPEC §5):
//   FILE.ts.csv   frame,t_ns                  capture timestamps, one row per dumped frame
//   FILE.imu.csv  t_ns,gx,gy,gz,ax,ay,az      body FRD, rad/s and m/s² (specific force)
//
// Strict: the header must be exactly those names; fields are integers (frame, t_ns) or finite
// decimals; frame numbers and times strictly increase (a gap in `frame` is a dropped frame, kept
// as the output's frame number); rates are range-checked. Blank lines are allowed only at the
// end. The first fault stops the parse: the rows before it are returned with the error.
//
// Value types and free functions; reentrant.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pose.h"
#include "replay/input_error.h"

namespace deckhand::replay {

struct FrameStamp {
  std::uint64_t frame = 0;
  std::int64_t t_ns = 0;
};

struct TimestampFile {
  std::vector<FrameStamp> rows;     // the good prefix
  std::optional<InputError> error;  // the first fault, if any
};
TimestampFile read_timestamps(const std::string& path);
TimestampFile parse_timestamps(const std::string& text, const std::string& name);

struct ImuSample {
  std::int64_t t_ns = 0;
  Vec3 gyro_rad_s = Vec3::Zero();
  Vec3 accel_m_s2 = Vec3::Zero();  // specific force
};

struct ImuFile {
  std::vector<ImuSample> samples;
  std::optional<InputError> error;
};
// Plausibility limits: |ω| per axis <= 50 rad/s, |f| per axis <= 400 m/s² (beyond any MEMS
// IMU's range: a larger value is a unit or column mistake).
ImuFile read_imu(const std::string& path);
ImuFile parse_imu(const std::string& text, const std::string& name);

// Whole-file read; nullopt + error text when the file cannot be read.
std::optional<std::string> read_text_file(const std::string& path, std::string* error);

}  // namespace deckhand::replay
