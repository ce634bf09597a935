#pragma once
// The daemon's stage interfaces and the messages between its threads (docs/daemon.md).
//
// The pipeline core (pipeline.h) is hardware-free: it talks to the camera, the IMU and the PPM
// emitter only through these interfaces, which src/wiring/ implements over drivers/ (V4L2,
// serial IMU, PpmSender) and src/pipeline/dry_run.h implements over a replay dump.
//
// Thread model: each source/sink is thread-bound to the one pipeline thread that calls it
// (FrameSource: dh-capture, or dh-depth for the range camera; ImuSource: dh-imu; RangeSource:
// dh-can; PilotSource: dh-pilot; CommandSink: dh-ppm). Their methods are called
// after start-up and must not allocate, lock or block beyond their own bounded wait.
#include <cstdint>
#include <span>

#include "core/frame_pool.h"
#include "estimation/samples.h"
#include "flight/pilot_input.h"
#include "vision/pose_estimator.h"

namespace deckhand::pipeline {

enum class SourcePoll : std::uint8_t {
  kFrame,  // `out` holds a frame (or an IMU batch)
  kNone,   // nothing within the timeout (a stall, or not due yet)
  kEnd,    // the source is exhausted (replay dump finished): the daemon may stop
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Waits at most `timeout_ms` for the next frame. The FrameRef's info().t_capture_ns is the
  // capture time on CLOCK_MONOTONIC.
  virtual SourcePoll next(FrameRef& out, int timeout_ms) noexcept = 0;
  virtual const char* name() const noexcept = 0;
  // Buffers of the source's pool that a FrameRef still holds (FramePool::held_count); asked
  // after the pipeline stopped, where anything but 0 is a leak.
  virtual std::size_t frames_held() const noexcept = 0;
};

class ImuSource {
 public:
  static constexpr std::size_t kMaxBatch = 32;
  virtual ~ImuSource() = default;
  // Fills `out` with up to out.size() samples (times on CLOCK_MONOTONIC, increasing), waiting
  // at most `timeout_ms`; returns how many.
  virtual std::size_t poll(std::span<est::ImuSample> out, int timeout_ms) noexcept = 0;
  virtual const char* name() const noexcept = 0;
};

// What the daemon tells the range link about itself (a DroneCAN node reports it in NodeStatus).
struct LinkHealth {
  bool initialising = true;  // no estimate yet
  bool imu_ok = false;
  bool vision_ok = false;
  bool failsafe = false;
};

// dh-can: range readings (a DroneCAN rangefinder) with their receive times on CLOCK_MONOTONIC.
class RangeSource {
 public:
  static constexpr std::size_t kMaxBatch = 8;
  virtual ~RangeSource() = default;
  // Fills `out` with up to out.size() readings, waiting at most `timeout_ms`; `health` is the
  // daemon's newest state for the source's status messages. Returns how many.
  virtual std::size_t poll(std::span<est::RangeSample> out, const LinkHealth& health,
                           int timeout_ms) noexcept = 0;
  virtual const char* name() const noexcept = 0;
};

// dh-pilot: the pilot's receiver (flight/pilot_input.h says what its channels mean).
class PilotSource {
 public:
  virtual ~PilotSource() = default;
  // Waits at most `timeout_ms` for a receiver frame; true with `out` filled when one came.
  virtual bool poll(flight::PilotFrame& out, int timeout_ms) noexcept = 0;
  virtual const char* name() const noexcept = 0;
};

// Normalised sticks as control/stick_command.h defines them (collective [0, 1], roll/pitch/yaw
// [-1, 1]). The pipeline speaks this one; the PPM adapter in src/wiring converts it into rc's
// TransmitterInputs (sticks plus arm and mode channels).
struct Sticks {
  double collective = 0.0;
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

// What dh-estimator publishes for dh-ppm (latest value wins).
struct TimedCommand {
  std::int64_t t_ns = 0;          // when the controller produced it (CLOCK_MONOTONIC)
  std::int64_t t_capture_ns = 0;  // capture time of the newest vision pose behind it (0: none)
  bool valid = false;             // false: deckhand is not flying (pilot or failsafe)
  Sticks command;
};

// The PPM side: one call per PPM frame period.
class CommandSink {
 public:
  virtual ~CommandSink() = default;
  // Sends one frame starting at `frame_start_ns`. `command.valid == false` or a command older
  // than the sink's timeout → the configured failsafe (a failsafe frame, or nothing).
  virtual void emit(const TimedCommand& command, std::int64_t frame_start_ns,
                    std::int64_t now_ns) noexcept = 0;
  virtual std::int64_t frame_period_ns() const noexcept = 0;
  virtual const char* name() const noexcept = 0;
};

// dh-vision → dh-estimator: a measurement with the time the pose became available.
struct PoseMessage {
  VisionMeasurement measurement;
  std::int64_t t_pose_ns = 0;
};

}  // namespace deckhand::pipeline
