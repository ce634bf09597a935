#include "sim/sim_loop.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/clock.h"
#include "pipeline/flight_core.h"
#include "rc/stick_mapper.h"
#include "render/loop_renderer.h"
#include "render/random.h"
#include "render/renderer.h"

namespace deckhand::sim {
namespace {

// The simulated CLOCK_MONOTONIC starts at 1 s: the daemon treats 0 as "never".
constexpr std::int64_t kClockStartNs = kNsPerS;

std::int64_t ns_of(double s) {
  return std::llround(s * 1e9);
}

// Events at a fixed rate, the k-th at round(k / rate): no drift from a rounded period.
class Schedule {
 public:
  explicit Schedule(double rate_hz) : rate_hz_(rate_hz) {}
  bool due(std::int64_t t_ns) const { return t_ns >= next_ns_; }
  void advance() { next_ns_ = ns_of(static_cast<double>(++k_) / rate_hz_); }

 private:
  double rate_hz_;
  std::int64_t k_ = 0;
  std::int64_t next_ns_ = 0;
};

// Values in flight until their due time, oldest first: vision results until capture + latency,
// IMU samples until their last byte has arrived (what the daemon's reader sees). Bounded: a
// full queue refuses (the producer's rate over the latency is far below the capacity).
template <typename T, std::size_t N>
class TimedQueue {
 public:
  bool push(const T& value, std::int64_t due_ns) {
    if (count_ == N) {
      return false;
    }
    slots_[(head_ + count_) % N] = Slot{value, due_ns};
    ++count_;
    return true;
  }
  const T* due(std::int64_t now_ns) const {
    return count_ > 0 && slots_[head_].due_ns <= now_ns ? &slots_[head_].value : nullptr;
  }
  void pop() {
    head_ = (head_ + 1) % N;
    --count_;
  }

 private:
  struct Slot {
    T value;
    std::int64_t due_ns = 0;
  };
  std::array<Slot, N> slots_{};
  std::size_t head_ = 0, count_ = 0;
};

Pose pose_of(const VehicleState& s) {
  return Pose{s.q_TB.toRotationMatrix(), s.p_TB};
}

// The body pose `dt` later at the present linear and angular velocity (motion blur's end).
Pose extrapolate(const VehicleState& s, double dt) {
  const Vec3 w = s.omega_B * dt;
  const double angle = w.norm();
  Mat3 dR = Mat3::Identity();
  if (angle > 0.0) {
    dR = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  }
  return Pose{s.q_TB.toRotationMatrix() * dR, s.p_TB + s.v_T * dt};
}

void validate(const SimSettings& s) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("simulation: ") + what + " must be > 0");
    }
  };
  positive(s.imu_rate_hz, "imu_rate_hz");
  positive(s.camera_fps, "camera_fps");
  positive(s.physics_step_s, "physics_step_s");
  positive(s.duration_s, "duration_s");
  positive(s.daemon.ekf.imu_rate_hz, "ekf.imu_rate_hz");
  positive(s.daemon.ppm.frame_period_us, "ppm.frame_period_us");
  if (s.camera_latency_s < 0.0 || s.exposure_s < 0.0 || s.camera_latency_jitter_s < 0.0) {
    throw std::invalid_argument("simulation: camera latency, its jitter and exposure must be >= 0");
  }
  positive(s.exposure_gain, "exposure_gain");
}

// The camera: the loop renderer where it knows the target, else the full renderer.
class SimCamera {
 public:
  SimCamera(const SimSettings& s) {
    if (s.camera_path == CameraPath::kLoop && render::LoopRenderer::supports(s.target)) {
      loop_ = std::make_unique<render::LoopRenderer>(s.camera, s.target);
    } else {
      full_ = std::make_unique<render::Renderer>(s.camera, s.target);
    }
  }
  std::size_t frame_bytes() const { return loop_ ? loop_->frame_bytes() : full_->frame_bytes(); }
  void render(const render::RenderRequest& req, std::span<std::uint8_t> out) {
    if (loop_) {
      loop_->render_into(req, out);
    } else {
      full_->render_into(req, out);
    }
  }
  bool full() const { return full_ != nullptr; }

 private:
  std::unique_ptr<render::LoopRenderer> loop_;
  std::unique_ptr<render::Renderer> full_;
};

// The angle between the body's z axis and the deck's normal (the deck frame's z).
double tilt_from_deck(const Mat3& R_TB) {
  return std::acos(std::clamp(R_TB(2, 2), -1.0, 1.0));
}

}  // namespace

SimResult run_sim(const SimSettings& s) {
  validate(s);
  SimResult out;
  // An H (and an H with a centred inner H) is the same after a half-turn.
  out.yaw_symmetry =
      s.target.is_h_marker() && (!s.target.inner || s.target.inner->offset_m.norm() == 0.0) ? 2 : 1;
  pipeline::FlightCore core(s.daemon, nullptr);
  Vehicle vehicle(s.vehicle, s.initial);
  ImuModel imu(s.imu, s.imu_rate_hz, s.seed);
  ImuWireDevice device;
  device.link = s.daemon.imu;
  device.gx1_gains = s.gx1_gains;
  device.mip_accel_range_m_s2 = s.mip_accel_range_m_s2;
  device.mip_gyro_range_rad_s = s.mip_gyro_range_rad_s;
  ImuWire wire(device, s.imu_rate_hz);
  TimedQueue<est::ImuSample, 8> imu_in_flight;
  est::ImuSample newest_attitude;  // the newest delivered sample with the unit's own attitude
  DeckMotion deck(s.deck);
  SimCamera renderer(s);
  out.full_renderer = renderer.full();
  std::vector<std::uint8_t> frame(renderer.frame_bytes());
  GustModel gusts(s.gusts, s.seed);
  render::Xoshiro256 jitter(render::mix64(s.seed ^ 0x6a6974746572ULL));
  std::unique_ptr<PoseEstimator> vision = replay::make_estimator(s.camera, s.target, s.estimator);
  StickMapper mapper(s.daemon.ppm);
  TrainerLink link(s.daemon.ppm, s.trainer);
  TimedQueue<VisionMeasurement, 16> deliveries;

  Schedule imu_due(s.imu_rate_hz), camera_due(s.camera_fps), core_due(s.daemon.ekf.imu_rate_hz),
      ppm_due(1e6 / s.daemon.ppm.frame_period_us);
  const std::int64_t step_ns = ns_of(s.physics_step_s);
  const std::int64_t end_ns = ns_of(s.duration_s);
  const std::int64_t latency_ns = ns_of(s.camera_latency_s);
  bool occluded = false, stalled = false, imu_out = false, flown = false;
  const std::int64_t stop_after_ns =
      s.stop_after_landing_s >= 0.0 ? ns_of(s.stop_after_landing_s) : -1;
  std::int64_t disarmed_ns = -1;
  std::size_t next_event = 0;
  pipeline::CoreCommand command;
  std::uint64_t frame_no = 0;
  const PixelFormat format = s.camera.model.pixel_format();
  const int width = s.camera.model.width(), height = s.camera.model.height();
  out.records.reserve(static_cast<std::size_t>(s.duration_s * s.daemon.ekf.imu_rate_hz) + 2);
  core.start(kClockStartNs);

  for (std::int64_t t = 0; t <= end_ns; t += step_ns) {
    const double t_s = static_cast<double>(t) * 1e-9;
    const std::int64_t now = kClockStartNs + t;
    while (next_event < s.events.size() && s.events[next_event].t_s <= t_s) {
      switch (s.events[next_event].kind) {
        case SimEventKind::kOcclusionStart: occluded = true; break;
        case SimEventKind::kOcclusionEnd: occluded = false; break;
        case SimEventKind::kCameraStallStart: stalled = true; break;
        case SimEventKind::kCameraStallEnd: stalled = false; break;
        case SimEventKind::kImuDropoutStart: imu_out = true; break;
        case SimEventKind::kImuDropoutEnd: imu_out = false; break;
      }
      ++next_event;
    }
    const DeckState ds = deck.at(t_s);
    const Pose deck_from_world = ds.world_from_deck().inverse();
    const VehicleState& vs = vehicle.state();

    if (imu_due.due(t)) {
      imu_due.advance();
      if (!imu_out) {
        est::ImuSample sample;
        const ImuReading reading = imu.sample(vehicle, t_s);
        vehicle.clear_impact();
        if (wire.deliver(reading, now, sample)) {
          (void)imu_in_flight.push(sample, wire.last().t_arrival_ns);
        }
      }
    }
    while (const est::ImuSample* sample = imu_in_flight.due(now)) {
      if (sample->has_attitude) {
        newest_attitude = *sample;  // the daemon's dh-imu → dh-vision attitude hint
      }
      core.add_imu(*sample);
      imu_in_flight.pop();
      ++out.counters.imu_samples;
    }
    if (camera_due.due(t)) {
      camera_due.advance();
      if (!stalled) {
        // The exposure is centred on now: blur from half an exposure before to half after.
        render::RenderRequest req;
        req.target_from_body = deck_from_world * pose_of(vs);
        if (s.exposure_s > 0.0) {
          req.target_from_body_end = deck_from_world * extrapolate(vs, 0.5 * s.exposure_s);
        }
        req.seed = s.seed * 1'000'003ULL + frame_no;
        req.scene_seed = s.seed;
        req.noise = s.camera_noise;
        req.exposure_gain = s.exposure_gain;
        req.moire.lights = s.moire_lights;
        if (occluded) {
          std::fill(frame.begin(), frame.end(), std::uint8_t{0});  // a covered lens
        } else {
          renderer.render(req, frame);
        }
        if (newest_attitude.has_attitude && vision->wants_attitude_hint()) {
          vision->set_attitude_hint(newest_attitude.attitude, newest_attitude.t_ns);
        }
        const VisionMeasurement m =
            vision->process(make_view(frame, format, width, height), frame_no, now);
        ++frame_no;
        ++out.counters.frames;
        out.counters.poses += m.ok() ? 1 : 0;
        std::int64_t delay_ns = latency_ns;
        if (s.camera_latency_jitter_s > 0.0) {
          delay_ns = std::max<std::int64_t>(
              0, latency_ns + ns_of(jitter.uniform(-1.0, 1.0) * s.camera_latency_jitter_s));
        }
        (void)deliveries.push(m, now + delay_ns);
      }
    }
    while (const VisionMeasurement* m = deliveries.due(now)) {
      core.add_vision(*m);
      deliveries.pop();
    }
    if (core_due.due(t)) {
      core_due.advance();
      pipeline::OperatorRequests ops;
      ops.arm = t_s >= s.engage_at_s;
      ops.engage = ops.arm && core.mode() != flight::FlightMode::kDisarmed;
      ops.land = s.land_at_s >= 0.0 && t_s >= s.land_at_s;
      command = core.step(now, nullptr, ops, true);
      ++out.counters.core_steps;
      flown = flown || pipeline::FlightCore::flying(command.mode);
      if (flown && command.mode == flight::FlightMode::kDisarmed) {
        StickCommand idle = StickCommand::neutral(0.0);  // landed: the pilot closes the throttle
        link.set_pilot_sticks(idle);
        if (disarmed_ns < 0 &&
            core.modes().last_transition().event == flight::FlightEvent::kTouchdown) {
          disarmed_ns = t;
          out.disarmed_s = t_s;
        }
      }

      SimRecord rec;
      rec.t_s = t_s;
      const Pose tb = deck_from_world * pose_of(vs);
      rec.p_true = tb.p;
      rec.p_level = ds.world_from_deck().R * tb.p;
      rec.att_true = euler_from_rotation(tb.R);
      rec.v_true = deck_from_world.R * vs.v_T;
      const est::NavState& nav = core.nav();
      rec.p_est = nav.p_TB;
      rec.att_est = nav.attitude;
      rec.nav_status = static_cast<std::uint8_t>(nav.status);
      rec.mode = command.mode;
      rec.command_valid = command.valid;
      rec.sticks = link.sticks_at(now);
      rec.trainer_active = link.trainer_active();
      rec.deck_heave_m = ds.heave_m;
      rec.deck_att = ds.attitude;
      rec.on_ground = vs.on_ground;
      rec.nis = nav.counters.nis;
      out.records.push_back(rec);
    }
    if (ppm_due.due(t)) {
      ppm_due.advance();
      ChannelFrame f;
      if (command.valid) {
        TransmitterInputs in;
        in.collective = command.sticks.collective;
        in.roll = command.sticks.roll;
        in.pitch = command.sticks.pitch;
        in.yaw = command.sticks.yaw;
        in.armed = true;
        mapper.map(in, f);
        link.push(f, now);
        ++out.counters.ppm_frames;
      } else if (s.daemon.ppm.failsafe_mode == PpmFailsafeMode::kHold) {
        link.push(mapper.failsafe_frame(), now);
        ++out.counters.ppm_frames;
      }  // kStop: no pulse train, the transmitter hands back to the pilot
    }

    const std::uint64_t touchdowns = vehicle.touchdowns();
    const double ground_z = deck.surface_z(t_s, vs.p_TB.x(), vs.p_TB.y());
    const Vec3 wind = s.wind_T + gusts.step(s.physics_step_s);
    const Eigen::Quaterniond q_before = vs.q_TB;  // the contact levels the vehicle
    vehicle.step(link.sticks_at(now), s.physics_step_s, wind, ground_z);
    if (vehicle.touchdowns() > touchdowns && out.touchdown_t_s < 0.0) {
      const VehicleState& after = vehicle.state();
      out.touchdown_t_s = t_s;
      out.touchdown_speed_m_s =
          vehicle.touchdown_speed_m_s() - deck.surface_rate(t_s, after.p_TB.x(), after.p_TB.y());
      const Pose tb = deck_from_world * pose_of(after);
      out.touchdown_p = tb.p;
      out.touchdown_deck_att = ds.attitude;
      out.touchdown_tilt_rad = tilt_from_deck(deck_from_world.R * q_before.toRotationMatrix());
    }
    if (stop_after_ns >= 0 && disarmed_ns >= 0 && t - disarmed_ns >= stop_after_ns) {
      break;
    }
  }
  out.counters.touchdowns = vehicle.touchdowns();
  out.counters.imu_bytes = wire.stats().bytes;
  out.level_frame = s.daemon.deck_motion.moving;
  if (!s.events.empty() && s.events.front().t_s <= s.duration_s) {
    out.first_event_s = s.events.front().t_s;
  }
  for (const SimEvent& e : s.events) {
    if (e.kind == SimEventKind::kOcclusionStart || e.kind == SimEventKind::kCameraStallStart ||
        e.kind == SimEventKind::kImuDropoutStart) {
      out.event_starts_s.push_back(e.t_s);
    }
  }
  return out;
}

double lateral_rms_m(const SimResult& r, double from_s, double to_s) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const SimRecord& rec : r.records) {
    if (rec.t_s >= from_s && rec.t_s <= to_s) {
      sum += rec.p_level.x() * rec.p_level.x() + rec.p_level.y() * rec.p_level.y();
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

}  // namespace deckhand::sim
