#include "sim/scenario_file.h"

#include <filesystem>

#include "core/number_text.h"
#include "sim/vehicle_file.h"

namespace deckhand::sim {
namespace {

constexpr double kScenarioDegToRad = deg_to_rad(1.0);

// `key = [[amplitude, frequency_hz, phase], ...]`, at most four components; `scale` converts the
// amplitude and phase units (degrees for roll and pitch).
void sinusoids(TableReader& t, const char* key, double amplitude_max, double scale,
               std::array<Sinusoid, DeckMotionParams::kMaxComponents>& out) {
  if (!t.has(key)) {
    return;
  }
  const std::vector<double> v = t.numbers(key, 3, 3 * DeckMotionParams::kMaxComponents, -1e6, 1e6);
  if (v.size() % 3 != 0) {
    t.fail(key, "needs amplitude, frequency_hz, phase triples");
  }
  for (std::size_t i = 0; i < v.size() / 3; ++i) {
    if (std::abs(v[3 * i]) > amplitude_max || v[3 * i + 1] < 0.0 || v[3 * i + 1] > 5.0) {
      t.fail(key, "amplitude or frequency out of range");
    }
    out[i] = Sinusoid{v[3 * i] * scale, v[3 * i + 1], v[3 * i + 2] * kScenarioDegToRad};
  }
}

SimEventKind event_kind(TableReader& t) {
  const std::string k =
      t.choice("kind", {"occlusion-start", "occlusion-end", "camera-stall-start",
                        "camera-stall-end", "imu-dropout-start", "imu-dropout-end"});
  if (k == "occlusion-start")
    return SimEventKind::kOcclusionStart;
  if (k == "occlusion-end")
    return SimEventKind::kOcclusionEnd;
  if (k == "camera-stall-start")
    return SimEventKind::kCameraStallStart;
  if (k == "camera-stall-end")
    return SimEventKind::kCameraStallEnd;
  if (k == "imu-dropout-start")
    return SimEventKind::kImuDropoutStart;
  return SimEventKind::kImuDropoutEnd;
}

std::string relative(const std::string& dir, const std::string& path) {
  return std::filesystem::path(path).is_absolute() ? path
                                                   : (std::filesystem::path(dir) / path).string();
}

}  // namespace

Scenario read_scenario(TableReader& root, const std::string& dir) {
  Scenario sc;
  SimSettings& s = sc.settings;
  sc.name = root.string("name");
  // A path that names nothing is refused at its own line (scenario:LINE:COL: camera: ...).
  const auto file = [&](const char* key) {
    std::string path = relative(dir, root.string(key));
    require_readable_file(root.origin(key), path);
    return path;
  };
  s.camera = load_camera_file(file("camera"));
  s.target = load_target_file(file("target"));
  if (root.has("vehicle")) {
    s.vehicle = load_vehicle_file(file("vehicle"));
  }
  s.duration_s = root.number("duration_s", 0.01, 36000.0);
  s.seed = static_cast<std::uint64_t>(root.integer_or("seed", 1, 0, INT64_MAX));
  s.physics_step_s = root.number_or("physics_step_s", s.physics_step_s, 1e-4, 0.01);
  s.engage_at_s = root.number_or("engage_at_s", s.engage_at_s, 0.0, 36000.0);
  s.land_at_s = root.number_or("land_at_s", s.land_at_s, -1.0, 36000.0);
  sc.metrics_from_s = root.number_or("metrics_from_s", 0.0, 0.0, s.duration_s);
  sc.metrics_from_origin = root.origin("metrics_from_s");
  if (sc.metrics_from_s >= s.duration_s) {
    root.fail("metrics_from_s", shortest_text(sc.metrics_from_s) +
                                    " leaves no metrics window: it must be below duration_s " +
                                    shortest_text(s.duration_s));
  }

  if (auto d = root.optional_table("daemon")) {
    s.estimator = replay::read_estimator_settings(*d);
    s.daemon = read_daemon_config(*d);
  }
  // A simulated vehicle has no real-time scheduling to prove.
  s.daemon.realtime.bench_mode = true;
  // The pilot's hands, and the daemon's bumpless start, at the vehicle's own hover collective
  // unless the scenario says otherwise.
  s.trainer.pilot_sticks = StickCommand::neutral(s.vehicle.hover_collective());

  if (auto i = root.optional_table("initial")) {
    s.initial.p_TB = read_vec3_or(*i, "position_m", s.initial.p_TB, -100.0, 100.0);
    s.initial.v_T = read_vec3_or(*i, "velocity_m_s", s.initial.v_T, -20.0, 20.0);
    const Vec3 rpy = read_vec3_or(*i, "rpy_deg", Vec3::Zero(), -180.0, 180.0) * kScenarioDegToRad;
    s.initial.q_TB = Eigen::Quaterniond(rotation_from_euler({rpy.x(), rpy.y(), rpy.z()}));
    i->finish();
  }
  // Released flying: rotors at the thrust that holds the weight.
  s.initial.rotor_n.fill(0.25 * s.vehicle.mass_kg * 9.80665);

  if (auto c = root.optional_table("camera_model")) {
    s.camera_fps = c->number_or("fps", s.camera_fps, 1.0, 500.0);
    s.camera_latency_s = c->number_or("latency_s", s.camera_latency_s, 0.0, 1.0);
    s.exposure_s = c->number_or("exposure_s", s.exposure_s, 0.0, 0.1);
    s.camera_noise = c->boolean_or("noise", s.camera_noise);
    s.camera_latency_jitter_s = c->number_or("latency_jitter_s", 0.0, 0.0, 0.5);
    s.exposure_gain = c->number_or("exposure_gain", s.exposure_gain, 0.01, 100.0);
    s.camera_path = c->choice_or("renderer", "loop", {"loop", "full"}) == "full"
                        ? CameraPath::kFull
                        : CameraPath::kLoop;
    c->finish();
  }
  if (auto m = root.optional_table("imu_model")) {
    s.imu_rate_hz = m->number_or("rate_hz", s.imu_rate_hz, 10.0, 2000.0);
    ImuErrors& e = s.imu;
    e.gyro_noise_rad_s_rthz = m->number_or("gyro_noise_rad_s_rthz", e.gyro_noise_rad_s_rthz, 0, 1);
    e.accel_noise_m_s2_rthz = m->number_or("accel_noise_m_s2_rthz", e.accel_noise_m_s2_rthz, 0, 10);
    e.gyro_bias_walk_rad_s2_rthz =
        m->number_or("gyro_bias_walk_rad_s2_rthz", e.gyro_bias_walk_rad_s2_rthz, 0, 1);
    e.accel_bias_walk_m_s3_rthz =
        m->number_or("accel_bias_walk_m_s3_rthz", e.accel_bias_walk_m_s3_rthz, 0, 10);
    e.gyro_bias_rad_s = read_vec3_or(*m, "gyro_bias_rad_s", e.gyro_bias_rad_s, -1.0, 1.0);
    e.accel_bias_m_s2 = read_vec3_or(*m, "accel_bias_m_s2", e.accel_bias_m_s2, -5.0, 5.0);
    e.vibration_m_s2 = m->number_or("vibration_m_s2", e.vibration_m_s2, 0, 50);
    if (m->has("ahrs_tilt_bias_deg")) {
      const std::vector<double> b = m->numbers("ahrs_tilt_bias_deg", 2, 2, -10.0, 10.0);
      e.ahrs_tilt_bias_rad = Vec2(b[0], b[1]) * kScenarioDegToRad;
    }
    e.ahrs_tilt_noise_rad = m->number_or("ahrs_tilt_noise_deg", 0.0, 0.0, 10.0) * kScenarioDegToRad;
    // The unit on the wire (its protocol and baud are the daemon's [imu], in [daemon.imu]).
    s.gx1_gains.accel_gain_scale =
        m->number_or("gx1_accel_gain_scale", s.gx1_gains.accel_gain_scale, 100.0, 65535.0);
    s.gx1_gains.gyro_gain_scale =
        m->number_or("gx1_gyro_gain_scale", s.gx1_gains.gyro_gain_scale, 100.0, 65535.0);
    s.mip_accel_range_m_s2 =
        m->number_or("mip_accel_range_m_s2", s.mip_accel_range_m_s2, 0.0, 2000.0);
    s.mip_gyro_range_rad_s =
        m->number_or("mip_gyro_range_rad_s", s.mip_gyro_range_rad_s, 0.0, 100.0);
    m->finish();
  }
  if (auto t = root.optional_table("trainer")) {
    s.trainer.latency_s = t->number_or("latency_s", s.trainer.latency_s, 0.0, 1.0);
    s.trainer.signal_timeout_s =
        t->number_or("signal_timeout_s", s.trainer.signal_timeout_s, 0.01, 5.0);
    t->finish();
  }
  if (auto d = root.optional_table("deck")) {
    sinusoids(*d, "heave_m", 2.0, 1.0, s.deck.heave);
    sinusoids(*d, "roll_deg", 20.0, kScenarioDegToRad, s.deck.roll);
    sinusoids(*d, "pitch_deg", 20.0, kScenarioDegToRad, s.deck.pitch);
    d->finish();
  }
  s.wind_T = read_vec3_or(root, "wind_m_s", s.wind_T, -30.0, 30.0);
  if (auto d = root.optional_table("dispersion")) {
    sc.dispersion = read_dispersion(*d);
    sc.has_dispersion = true;
  }
  if (auto g = root.optional_table("goals")) {
    sc.goals = Goals::read(*g);
  }
  for (TableReader& e : root.tables("event")) {
    SimEvent ev;
    ev.t_s = e.number("t_s", 0.0, s.duration_s);
    ev.kind = event_kind(e);
    if (!s.events.empty() && ev.t_s < s.events.back().t_s) {
      e.fail("t_s", "events must be in time order");
    }
    s.events.push_back(ev);
    e.finish();
  }
  root.finish();
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  TomlDocument doc = TomlDocument::load(path);
  TableReader root = doc.root();
  Scenario sc = read_scenario(root, std::filesystem::path(path).parent_path().string());
  sc.path = path;
  return sc;
}

}  // namespace deckhand::sim
