#include "companion/autopilot_link.h"

#include <algorithm>
#include <cstring>
#include <ctime>
#include <type_traits>
#include <variant>

#include "core/clock.h"

namespace deckhand::companion {

namespace tm = deckhand::telemetry;

namespace {

constexpr std::int64_t kHeartbeatPeriodNs = kNsPerS;
constexpr std::int64_t kStreamRefreshNs = 10 * kNsPerS;
constexpr std::int64_t kScaledFallbackNs = 2 * kNsPerS;
constexpr std::int64_t kClockLogNs = 10 * kNsPerS;
constexpr double kMilliG = 9.80665e-3;

std::int64_t ns_of(double s) {
  return static_cast<std::int64_t>(s * 1e9);
}

void nap_ms(int ms) noexcept {
  timespec ts{ms / 1000, static_cast<long>(ms % 1000) * 1'000'000L};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
  }
}

}  // namespace

AutopilotLink::AutopilotLink(const AutopilotConfig& config, ByteLink& link, LogChannel* log,
                             bool want_sim_state)
    : config_(config),
      link_(link),
      log_(log),
      want_sim_state_(want_sim_state),
      encoder_(config.system_id, config.component_id) {
  lt_settings_.form = config.landing_target;
  lt_settings_.target_num = config.target_num;
  lt_settings_.target_size_m = config.target_size_m;
}

bool AutopilotLink::offer_sighting(const Sighting& s) noexcept {
  if (!sightings_.try_push(s)) {
    sightings_full_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return true;
}

bool AutopilotLink::offer_command(const OutgoingCommand& c) noexcept {
  return commands_.try_push(c);
}

bool AutopilotLink::offer_text(std::uint8_t severity, const char* text) noexcept {
  return texts_.try_push(tm::StatusText::make(severity, text));
}

void AutopilotLink::drop_transport_for(double for_s, std::int64_t now_ns) noexcept {
  link_.close();
  closed_until_ns_ = now_ns + ns_of(for_s);
  status_.transport_open = false;
  if (log_ != nullptr) {
    log_->log(LogLevel::kWarning, "autopilot link {}: dropped on purpose for {} s", link_.name(),
              for_s);
  }
}

template <class M>
bool AutopilotLink::send(const M& m) noexcept {
  const std::size_t n = encoder_.encode(m, tx_);
  if (n == 0 || !link_.is_open()) {
    return false;
  }
  if (!link_.write(std::span<const std::uint8_t>(tx_.data(), n))) {
    ++status_.counters.write_failures;
    return false;
  }
  ++status_.counters.frames_out;
  return true;
}

bool AutopilotLink::send_command(std::uint16_t command, std::array<float, 7> params) noexcept {
  tm::CommandLong c;
  c.command = command;
  c.param = params;
  c.target_system = config_.target_system;
  c.target_component = config_.target_component;
  return send(c);
}

void AutopilotLink::request_streams() noexcept {
  auto interval = [this](std::uint32_t id, double rate_hz) {
    (void)send_command(tm::kCmdSetMessageInterval,
                       {static_cast<float>(id), static_cast<float>(1e6 / rate_hz), 0, 0, 0, 0, 0});
  };
  const double imu = config_.imu_rate_hz;
  interval(tm::HighresImu::kInfo.id, imu);
  interval(tm::Attitude::kInfo.id, imu);
  if (scaled_requested_) {
    interval(tm::ScaledImu::kInfo.id, imu);
  }
  interval(tm::LocalPositionNed::kInfo.id, 10.0);
  interval(tm::GlobalPositionInt::kInfo.id, 5.0);
  interval(tm::EkfStatusReport::kInfo.id, 2.0);
  interval(tm::ExtendedSysState::kInfo.id, 2.0);
  interval(tm::SysStatus::kInfo.id, 1.0);
  interval(tm::DistanceSensor::kInfo.id, 10.0);
  if (want_sim_state_) {
    interval(tm::SimState::kInfo.id, 50.0);
  }
}

void AutopilotLink::imu_sample(std::int64_t remote_ns, const Vec3& gyro, const Vec3& accel,
                               std::int64_t rx_ns) noexcept {
  ++status_.counters.imu_samples;
  std::int64_t t = clock_.valid() ? std::min(clock_.to_local(remote_ns), rx_ns) : rx_ns;
  t = std::max(t, last_imu_ns_ + 1);  // a clock correction must not send time backwards
  last_imu_ns_ = t;
  if (imu_n_ >= imu_out_.size()) {
    return;
  }
  est::ImuSample& s = imu_out_[imu_n_++];
  s.t_ns = t;
  s.gyro_rad_s = gyro;
  s.accel_m_s2 = accel;
  s.has_attitude = status_.attitude.time_boot_ms != 0;
  s.attitude = {status_.attitude.roll, status_.attitude.pitch, status_.attitude.yaw};
}

void AutopilotLink::on_frame(const tm::Frame& f, std::int64_t rx_ns) noexcept {
  ++status_.counters.frames_in;
  dirty_ = true;
  const tm::Message msg = tm::decode(f);
  // TIMESYNC requests are answered whoever asks; everything else only from our autopilot.
  if (const auto* ts = std::get_if<tm::Timesync>(&msg)) {
    if (ts->tc1 == 0) {
      tm::Timesync answer;
      answer.tc1 = rx_ns;
      answer.ts1 = ts->ts1;
      answer.target_system = f.sysid;
      answer.target_component = f.compid;
      (void)send(answer);
    } else if (f.sysid == config_.target_system && timesync_sent_ns_ != 0 &&
               ts->ts1 == timesync_sent_ns_) {
      (void)clock_.add_round_trip(ts->ts1, ts->tc1, rx_ns);
      timesync_sent_ns_ = 0;
    }
    return;
  }
  if (f.sysid != config_.target_system || f.compid != config_.target_component) {
    return;
  }
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, tm::Heartbeat>) {
          ++status_.counters.heartbeats_in;
          status_.armed = (m.base_mode & 128) != 0;
          status_.custom_mode = m.custom_mode;
          status_.mav_type = m.type;
          status_.autopilot = m.autopilot;
          status_.system_status = m.system_status;
          status_.last_heartbeat_ns = rx_ns;
          if (!status_.heartbeat_ok) {
            status_.heartbeat_ok = true;
            if (status_.counters.heartbeat_losses > 0) {
              ++status_.counters.heartbeat_regains;
              if (log_ != nullptr) {
                log_->log(LogLevel::kNotice, "autopilot heartbeat regained (loss {})",
                          status_.counters.heartbeat_losses);
              }
            } else if (log_ != nullptr) {
              log_->log(LogLevel::kNotice, "autopilot found: system {} type {} autopilot {}",
                        f.sysid, m.type, m.autopilot);
            }
            last_stream_request_ns_ = rx_ns;
            request_streams();  // after a reboot or a link loss the rates are the defaults
            (void)send(tm::StatusText::make(6, "deckhand: companion up"));
          }
        } else if constexpr (std::is_same_v<M, tm::Attitude>) {
          status_.attitude = m;
          clock_.add_one_way(static_cast<std::int64_t>(m.time_boot_ms) * kNsPerMs, rx_ns);
        } else if constexpr (std::is_same_v<M, tm::HighresImu>) {
          use_highres_ = true;
          imu_sample(static_cast<std::int64_t>(m.time_usec) * kNsPerUs,
                     Vec3(m.xgyro, m.ygyro, m.zgyro), Vec3(m.xacc, m.yacc, m.zacc), rx_ns);
        } else if constexpr (std::is_same_v<M, tm::ScaledImu>) {
          if (!use_highres_ && m.instance == 0) {
            imu_sample(static_cast<std::int64_t>(m.time_boot_ms) * kNsPerMs,
                       Vec3(m.xgyro, m.ygyro, m.zgyro) * 1e-3,
                       Vec3(m.xacc, m.yacc, m.zacc) * kMilliG, rx_ns);
          }
        } else if constexpr (std::is_same_v<M, tm::LocalPositionNed>) {
          status_.local = m;
          status_.have_local = true;
          clock_.add_one_way(static_cast<std::int64_t>(m.time_boot_ms) * kNsPerMs, rx_ns);
        } else if constexpr (std::is_same_v<M, tm::GlobalPositionInt>) {
          status_.global = m;
        } else if constexpr (std::is_same_v<M, tm::SysStatus>) {
          status_.sys = m;
        } else if constexpr (std::is_same_v<M, tm::DistanceSensor>) {
          status_.distance = m;
        } else if constexpr (std::is_same_v<M, tm::EkfStatusReport>) {
          status_.ekf_flags = m.flags;
        } else if constexpr (std::is_same_v<M, tm::ExtendedSysState>) {
          status_.landed_state = m.landed_state;
        } else if constexpr (std::is_same_v<M, tm::StatusText>) {
          status_.last_text = m;
          ++status_.counters.statustexts_in;
        } else if constexpr (std::is_same_v<M, tm::CommandAck>) {
          status_.ack = m;
          ++status_.ack_count;
        } else if constexpr (std::is_same_v<M, tm::SimState>) {
          truth_.sim = m;
          truth_.t_rx_ns = rx_ns;
          truth_.t_remote_ns = clock_.valid() ? clock_.to_remote(rx_ns) : 0;
          truth_.fix_NE = truth_smoother_.add(m, truth_.t_remote_ns);
          status_.sim_fix_NE = truth_.fix_NE;
          status_.sim = m;
          status_.have_sim = true;
          status_.sim_rx_ns = rx_ns;
          ++status_.sim_count;
          ++truth_.count;
          truth_box_.publish(truth_);
        }
      },
      msg);
}

void AutopilotLink::send_sightings(std::int64_t now_ns) noexcept {
  const std::int64_t max_age = ns_of(config_.max_sighting_age_s);
  while (const Sighting* s = sightings_.front()) {
    const Sighting sg = *s;
    sightings_.pop();
    ++status_.counters.sightings;
    dirty_ = true;
    if (now_ns - sg.t_capture_ns > max_age) {
      ++status_.counters.stale_sightings;
      if (log_ != nullptr) {
        log_->log(LogLevel::kWarning, "LANDING_TARGET not sent: frame {} ms old (limit {} ms)",
                  static_cast<double>(now_ns - sg.t_capture_ns) * 1e-6,
                  config_.max_sighting_age_s * 1e3);
      }
      continue;
    }
    if (!clock_.valid()) {
      ++status_.counters.unusable_sightings;
      continue;
    }
    const std::int64_t remote = clock_.to_remote(sg.t_capture_ns);
    const auto usec = static_cast<std::uint64_t>(std::max<std::int64_t>(remote / kNsPerUs, 1));
    if (usec <= last_sent_usec_) {
      ++status_.counters.unordered_sightings;
      continue;
    }
    tm::VehicleInLocal vehicle;
    vehicle.R_NB =
        rotation_from_euler({status_.attitude.roll, status_.attitude.pitch, status_.attitude.yaw});
    vehicle.p_N = Vec3(status_.local.x, status_.local.y, status_.local.z);
    tm::LandingTarget lt;
    if (!tm::make_landing_target(sg.t_B, usec, lt_settings_, vehicle, lt)) {
      ++status_.counters.unusable_sightings;
      continue;
    }
    if (send(lt)) {
      ++status_.counters.landing_targets;
      last_sent_usec_ = usec;
      last_target_ns_ = now_ns;
      if (!target_in_view_) {
        target_in_view_ = true;
        (void)send(tm::StatusText::make(6, "deckhand: target acquired"));
      }
    }
  }
}

void AutopilotLink::send_due(std::int64_t now_ns) noexcept {
  if (now_ns - last_heartbeat_out_ns_ >= kHeartbeatPeriodNs) {
    last_heartbeat_out_ns_ = now_ns;
    tm::Heartbeat hb;  // MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID, active
    (void)send(hb);
  }
  const auto ts_period = static_cast<std::int64_t>(1e9 / config_.timesync_rate_hz);
  if (now_ns - last_timesync_ns_ >= ts_period) {
    last_timesync_ns_ = now_ns;
    tm::Timesync ts;
    ts.tc1 = 0;
    ts.ts1 = now_ns;
    ts.target_system = config_.target_system;
    ts.target_component = config_.target_component;
    if (send(ts)) {
      timesync_sent_ns_ = now_ns;
    }
  }
  if (status_.heartbeat_ok) {
    if (!use_highres_ && !scaled_requested_ &&
        now_ns - last_stream_request_ns_ >= kScaledFallbackNs) {
      scaled_requested_ = true;  // no HIGHRES_IMU from this autopilot: SCALED_IMU instead
      last_stream_request_ns_ = 0;
    }
    if (now_ns - last_stream_request_ns_ >= kStreamRefreshNs) {
      last_stream_request_ns_ = now_ns;
      request_streams();
    }
  }
  while (const OutgoingCommand* c = commands_.front()) {
    OutgoingCommand cmd = *c;
    commands_.pop();
    switch (cmd.kind) {
      case OutgoingCommand::Kind::kCommandLong:
        cmd.command.target_system = config_.target_system;
        cmd.command.target_component = config_.target_component;
        (void)send(cmd.command);
        break;
      case OutgoingCommand::Kind::kPositionTarget:
        cmd.position.target_system = config_.target_system;
        cmd.position.target_component = config_.target_component;
        (void)send(cmd.position);
        break;
      case OutgoingCommand::Kind::kParamSet:
        cmd.param.target_system = config_.target_system;
        cmd.param.target_component = config_.target_component;
        (void)send(cmd.param);
        break;
    }
  }
  if (target_in_view_ && now_ns - last_target_ns_ > kNsPerS) {
    target_in_view_ = false;
    (void)send(tm::StatusText::make(4, "deckhand: target lost"));
  }
  while (const tm::StatusText* t = texts_.front()) {
    (void)send(*t);
    texts_.pop();
  }
  if (log_ != nullptr && clock_.valid() && now_ns - last_clock_log_ns_ >= kClockLogNs) {
    last_clock_log_ns_ = now_ns;
    log_->log(LogLevel::kInfo,
              "autopilot clock: offset {} s, drift {} ppm, round trip {} ms, "
              "steps {}",
              static_cast<double>(clock_.offset_ns(now_ns)) * 1e-9, clock_.drift_ppm(),
              clock_.last_round_trip_s() * 1e3, clock_.steps());
  }
  send_sightings(now_ns);
}

void AutopilotLink::check_heartbeat(std::int64_t now_ns) noexcept {
  if (status_.heartbeat_ok &&
      now_ns - status_.last_heartbeat_ns > ns_of(config_.heartbeat_timeout_s)) {
    status_.heartbeat_ok = false;
    ++status_.counters.heartbeat_losses;
    dirty_ = true;
    if (log_ != nullptr) {
      log_->log(LogLevel::kWarning, "autopilot heartbeat lost: none for {} s (fault {})",
                config_.heartbeat_timeout_s, status_.counters.heartbeat_losses);
    }
  }
}

void AutopilotLink::publish() noexcept {
  if (!dirty_) {
    return;
  }
  dirty_ = false;
  status_.transport_open = link_.is_open();
  status_.clock_valid = clock_.valid();
  status_.clock_rate = clock_.rate();
  status_.clock_drift_ppm = clock_.drift_ppm();
  status_.clock_offset_ns = clock_.valid() ? clock_.offset_ns(monotonic_ns()) : 0;
  status_.round_trip_s = clock_.last_round_trip_s();
  status_.clock_steps = clock_.steps();
  status_.parser = parser_.stats();
  status_.counters.sightings_dropped = sightings_full_.load(std::memory_order_relaxed);
  status_box_.publish(status_);
}

std::size_t AutopilotLink::poll(std::span<est::ImuSample> imu_out, int timeout_ms) noexcept {
  imu_out_ = imu_out;
  imu_n_ = 0;
  std::int64_t now = monotonic_ns();
  if (const std::int64_t ms = drop_request_ms_.exchange(0, std::memory_order_acq_rel); ms > 0) {
    drop_transport_for(static_cast<double>(ms) * 1e-3, now);
  }
  if (!link_.is_open()) {
    if (now >= closed_until_ns_ && now >= next_open_ns_) {
      if (link_.open()) {
        ++status_.counters.reopens;
        parser_.reset();
        last_stream_request_ns_ = 0;  // ask for the streams again on a new connection
        if (log_ != nullptr) {
          log_->log(LogLevel::kNotice, "autopilot link {} open", link_.name());
        }
      } else {
        next_open_ns_ = now + ns_of(config_.reconnect_s);
      }
      dirty_ = true;
    }
    if (!link_.is_open()) {
      nap_ms(std::max(1, std::min(timeout_ms, 50)));
      now = monotonic_ns();
      // Sightings cannot go anywhere: drop them as they age (counted when popped).
      send_sightings(now);
      check_heartbeat(now);
      publish();
      return 0;
    }
  }
  send_due(now);
  const long n = link_.read(rx_, timeout_ms);
  const std::int64_t rx_ns = monotonic_ns();
  if (n < 0) {
    ++status_.counters.transport_failures;
    next_open_ns_ = rx_ns + ns_of(config_.reconnect_s);
    dirty_ = true;
    if (log_ != nullptr) {
      log_->log(LogLevel::kWarning, "autopilot link {} failed; reopening in {} s", link_.name(),
                config_.reconnect_s);
    }
  } else if (n > 0) {
    parser_.feed(std::span<const std::uint8_t>(rx_.data(), static_cast<std::size_t>(n)),
                 [&](const tm::Frame& f) { on_frame(f, rx_ns); });
    send_sightings(rx_ns);
  }
  check_heartbeat(rx_ns);
  publish();
  return imu_n_;
}

}  // namespace deckhand::companion
