#pragma once
// The companion computer's side of one MAVLink link to an autopilot (docs/autopilot.md), over a
// ByteLink transport: everything deckhand reads and sends, with no thread of its own and no
// clock of its own (now_ns is passed in), so the daemon, `deckhand sitl` and the tests run the
// same code.
//
// Reads: HEARTBEAT (armed, mode; the link is lost after heartbeat_timeout_s without one),
// SYS_STATUS, ATTITUDE, ATTITUDE_QUATERNION, HIGHRES_IMU or SCALED_IMU (→ IMU samples with the
// autopilot's attitude, stamped on our clock through the clock sync), LOCAL_POSITION_NED,
// GLOBAL_POSITION_INT, DISTANCE_SENSOR, EKF_STATUS_REPORT, EXTENDED_SYS_STATE, STATUSTEXT,
// COMMAND_ACK, TIMESYNC (answers to ours, and requests it answers) and SIM_STATE (SITL truth).
// Sends: HEARTBEAT (MAV_TYPE_ONBOARD_CONTROLLER) at 1 Hz, SET_MESSAGE_INTERVAL for what it
// reads whenever the autopilot's heartbeat (re)appears, TIMESYNC requests, LANDING_TARGET for
// each sighting (the capture time in the autopilot's clock; sightings older than
// max_sighting_age_s or not newer than the last one sent are refused and counted), and the
// STATUSTEXT and commands other threads queue, and its own STATUSTEXT on state changes
// ("deckhand: companion up", "deckhand: target acquired", "deckhand: target lost" after 1 s
// without a LANDING_TARGET).
//
// Thread model: poll() and everything not marked otherwise is thread-bound to the link's thread
// (dh-imu in companion mode). offer_sighting() is for one producer thread (dh-vision),
// offer_command() and offer_text() for one control thread each; status_box() and truth_box()
// are read by one reader each. After construction nothing allocates.
#include <array>
#include <atomic>
#include <cstdint>
#include <span>

#include "companion/byte_link.h"
#include "companion/truth_smoother.h"
#include "core/log.h"
#include "core/mailbox.h"
#include "core/spsc_ring.h"
#include "estimation/samples.h"
#include "telemetry/autopilot_config.h"
#include "telemetry/clock_sync.h"
#include "telemetry/landing_target.h"
#include "telemetry/mavlink.h"
#include "telemetry/mavlink_decode.h"
#include "telemetry/mavlink_parser.h"

namespace deckhand::companion {

// A frame's measurement for the autopilot: the target's centre in the body frame at capture.
struct Sighting {
  std::int64_t t_capture_ns = 0;  // CLOCK_MONOTONIC
  Vec3 t_B = Vec3::Zero();
};

// A command another thread asks the link to send (to the autopilot's system and component).
struct OutgoingCommand {
  enum class Kind : std::uint8_t { kCommandLong, kPositionTarget, kParamSet };
  Kind kind = Kind::kCommandLong;
  telemetry::CommandLong command;
  telemetry::SetPositionTargetLocalNed position;
  telemetry::ParamSet param;
};

struct LinkCounters {
  std::uint64_t frames_in = 0;
  std::uint64_t frames_out = 0;
  std::uint64_t write_failures = 0;
  std::uint64_t heartbeats_in = 0;
  std::uint64_t heartbeat_losses = 0;  // the autopilot's heartbeat stopped (fault)
  std::uint64_t heartbeat_regains = 0;
  std::uint64_t transport_failures = 0;  // read failed: closed, then reopened
  std::uint64_t reopens = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t sightings = 0;            // offered
  std::uint64_t landing_targets = 0;      // sent
  std::uint64_t stale_sightings = 0;      // older than max_sighting_age_s when offered/sent
  std::uint64_t unordered_sightings = 0;  // not newer than the last one sent
  std::uint64_t unusable_sightings = 0;   // no clock yet, or no usable target vector
  std::uint64_t sightings_dropped = 0;    // the ring was full
  std::uint64_t statustexts_in = 0;
};

// The autopilot as deckhand last heard it (published after every poll that changed it).
struct AutopilotStatus {
  bool transport_open = false;
  bool heartbeat_ok = false;  // a HEARTBEAT within heartbeat_timeout_s
  std::int64_t last_heartbeat_ns = 0;
  bool armed = false;
  std::uint32_t custom_mode = 0;
  std::uint8_t mav_type = 0;
  std::uint8_t autopilot = 0;
  std::uint8_t system_status = 0;
  std::uint16_t ekf_flags = 0;
  std::uint8_t landed_state = 0;  // EXTENDED_SYS_STATE (0: not reported)
  bool have_local = false;
  telemetry::LocalPositionNed local;
  telemetry::Attitude attitude;
  telemetry::GlobalPositionInt global;
  telemetry::SysStatus sys;
  telemetry::DistanceSensor distance;
  // The newest COMMAND_ACK (ack_count counts them, so a reader sees each new one).
  telemetry::CommandAck ack;
  std::uint64_t ack_count = 0;
  telemetry::StatusText last_text;
  bool have_sim = false;  // SIM_STATE (SITL truth), newest
  telemetry::SimState sim;
  std::int64_t sim_rx_ns = 0;  // when it arrived (CLOCK_MONOTONIC)
  std::uint64_t sim_count = 0;
  Vec2 sim_fix_NE = Vec2::Zero();  // below its 1e-7° quantum (companion/truth_smoother.h) [m]
  // The clock sync (telemetry/clock_sync.h).
  bool clock_valid = false;
  double clock_rate = 1.0;
  double clock_drift_ppm = 0.0;
  std::int64_t clock_offset_ns = 0;
  double round_trip_s = 0.0;
  std::uint64_t clock_steps = 0;
  LinkCounters counters;
  telemetry::ParserStats parser;
};

// SIM_STATE with the time it arrived (the truth a SITL run renders from).
struct TruthSample {
  telemetry::SimState sim;
  std::int64_t t_rx_ns = 0;      // CLOCK_MONOTONIC
  std::int64_t t_remote_ns = 0;  // the same instant on the autopilot's clock (0: no sync yet)
  std::uint64_t count = 0;
  Vec2 fix_NE = Vec2::Zero();  // add to its quantised north/east (companion/truth_smoother.h)
};

class AutopilotLink {
 public:
  static constexpr std::size_t kSightingRing = 16;
  static constexpr std::size_t kCommandRing = 16;
  static constexpr std::size_t kTextRing = 8;

  // `log` may be null. `want_sim_state`: also ask for SIM_STATE (SITL only).
  AutopilotLink(const AutopilotConfig& config, ByteLink& link, LogChannel* log,
                bool want_sim_state = false);
  AutopilotLink(const AutopilotLink&) = delete;
  AutopilotLink& operator=(const AutopilotLink&) = delete;

  // One turn of the link thread: reopens a failed transport when due, reads what comes within
  // `timeout_ms`, decodes and routes it, sends what is due. IMU samples (oldest first, on
  // CLOCK_MONOTONIC) go to `imu_out`; returns how many (at most imu_out.size() per call: the
  // rest of a burst is counted in status().counters.imu_samples but not returned).
  std::size_t poll(std::span<est::ImuSample> imu_out, int timeout_ms) noexcept;

  // Producer side (one thread each); false when the ring is full (counted).
  bool offer_sighting(const Sighting& s) noexcept;
  bool offer_command(const OutgoingCommand& c) noexcept;
  bool offer_text(std::uint8_t severity, const char* text) noexcept;

  Mailbox<AutopilotStatus>& status_box() noexcept { return status_box_; }
  Mailbox<TruthSample>& truth_box() noexcept { return truth_box_; }

  // Link-thread views.
  const AutopilotStatus& status() const noexcept { return status_; }
  const telemetry::ClockSync& clock_sync() const noexcept { return clock_; }

  // For fault tests: close the transport now and keep it closed for `for_s` (link thread), or
  // ask for that from any thread (done at the next poll).
  void drop_transport_for(double for_s, std::int64_t now_ns) noexcept;
  void request_drop(double for_s) noexcept {
    drop_request_ms_.store(static_cast<std::int64_t>(for_s * 1e3), std::memory_order_release);
  }

 private:
  void on_frame(const telemetry::Frame& f, std::int64_t rx_ns) noexcept;
  void send_due(std::int64_t now_ns) noexcept;
  void send_sightings(std::int64_t now_ns) noexcept;
  void request_streams() noexcept;
  template <class M>
  bool send(const M& m) noexcept;
  bool send_command(std::uint16_t command, std::array<float, 7> params) noexcept;
  void check_heartbeat(std::int64_t now_ns) noexcept;
  void publish() noexcept;
  void imu_sample(std::int64_t remote_ns, const Vec3& gyro, const Vec3& accel,
                  std::int64_t rx_ns) noexcept;

  AutopilotConfig config_;
  ByteLink& link_;
  LogChannel* log_;
  bool want_sim_state_;
  telemetry::MavlinkEncoder encoder_;
  telemetry::MavlinkParser parser_;
  telemetry::ClockSync clock_;
  TruthSmoother truth_smoother_;
  telemetry::LandingTargetSettings lt_settings_;

  SpscRing<Sighting, kSightingRing> sightings_;
  SpscRing<OutgoingCommand, kCommandRing> commands_;
  SpscRing<telemetry::StatusText, kTextRing> texts_;
  Mailbox<AutopilotStatus> status_box_;
  Mailbox<TruthSample> truth_box_;

  AutopilotStatus status_;
  TruthSample truth_;
  std::array<std::uint8_t, 512> rx_{};
  std::array<std::uint8_t, telemetry::kMaxFrameBytes> tx_{};

  // IMU samples of this poll (written by on_frame).
  std::span<est::ImuSample> imu_out_;
  std::size_t imu_n_ = 0;
  bool use_highres_ = false;  // HIGHRES_IMU seen: SCALED_IMU ignored from then on
  bool scaled_requested_ = false;
  std::int64_t last_imu_ns_ = 0;

  std::int64_t last_heartbeat_out_ns_ = 0;
  std::int64_t last_timesync_ns_ = 0;
  std::int64_t last_stream_request_ns_ = 0;
  std::int64_t timesync_sent_ns_ = 0;  // our pending request's time (0: none)
  std::int64_t closed_until_ns_ = 0;
  std::int64_t next_open_ns_ = 0;
  std::int64_t last_clock_log_ns_ = 0;
  std::uint64_t last_sent_usec_ = 0;
  std::int64_t last_target_ns_ = 0;  // last LANDING_TARGET sent (local)
  bool target_in_view_ = false;      // for the STATUSTEXT on acquisition and loss
  bool dirty_ = true;
  std::atomic<std::uint64_t> sightings_full_{0};
  std::atomic<std::int64_t> drop_request_ms_{0};  // offer_sighting's producer counts here
};

}  // namespace deckhand::companion
