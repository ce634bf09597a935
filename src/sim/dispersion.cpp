#include "sim/dispersion.h"

#include <algorithm>
#include <cmath>

#include "render/random.h"
#include "render/renderer.h"

namespace deckhand::sim {
namespace {

constexpr double kDispersionDegToRad = deg_to_rad(1.0);

// Independent streams for the draws and for what runs inside the flight, all from the run seed.
constexpr std::uint64_t kDrawStream = 0x64726177ULL;

Vec3 vec3_or(TableReader& t, const char* key, const Vec3& fallback, double lo, double hi) {
  if (!t.has(key)) {
    return fallback;
  }
  const std::vector<double> v = t.numbers(key, 3, 3, lo, hi);
  return Vec3(v[0], v[1], v[2]);
}

// A relative ± (a fraction below 1: no quantity may flip sign or vanish).
double fraction_or(TableReader& t, const char* key) {
  return t.number_or(key, 0.0, 0.0, 0.9);
}

class Draws {
 public:
  explicit Draws(std::uint64_t seed) : gauss_(render::mix64(seed ^ kDrawStream)) {}
  double uniform_pm(double pm) { return pm > 0.0 ? pm * gauss_.rng().uniform(-1.0, 1.0) : 0.0; }
  double uniform(double lo, double hi) { return hi > lo ? gauss_.rng().uniform(lo, hi) : lo; }
  double normal(double sigma) { return sigma > 0.0 ? sigma * gauss_.next() : 0.0; }
  Vec3 uniform_pm(const Vec3& pm) {
    return {uniform_pm(pm.x()), uniform_pm(pm.y()), uniform_pm(pm.z())};
  }
  Vec3 normal(const Vec3& s) { return {normal(s.x()), normal(s.y()), normal(s.z())}; }
  Vec3 normal3(double s) { return {normal(s), normal(s), normal(s)}; }

 private:
  render::GaussianSampler gauss_;
};

void disperse_components(std::array<Sinusoid, DeckMotionParams::kMaxComponents>& comps,
                         double amplitude_pm, double frequency_pm, bool random_phase, Draws& d) {
  for (Sinusoid& c : comps) {
    // Every component draws the same number of values whether it is used or not, so the
    // stream does not depend on how many components the scenario has.
    const double a = 1.0 + d.uniform_pm(amplitude_pm);
    const double f = 1.0 + d.uniform_pm(frequency_pm);
    const double phase = d.uniform(0.0, 2.0 * kPi);
    if (c.amplitude == 0.0) {
      continue;
    }
    c.amplitude *= a;
    c.frequency_hz *= f;
    if (random_phase) {
      c.phase_rad = phase;
    }
  }
}

double largest_amplitude(const std::array<Sinusoid, DeckMotionParams::kMaxComponents>& comps) {
  double sum = 0.0;
  for (const Sinusoid& c : comps) {
    sum += std::abs(c.amplitude);
  }
  return sum;
}

}  // namespace

Dispersion read_dispersion(TableReader& t) {
  Dispersion d;
  d.position_pm_m = vec3_or(t, "position_pm_m", d.position_pm_m, 0.0, 10.0);
  d.velocity_sigma_m_s = vec3_or(t, "velocity_sigma_m_s", d.velocity_sigma_m_s, 0.0, 5.0);
  d.yaw_pm_deg = t.number_or("yaw_pm_deg", d.yaw_pm_deg, 0.0, 180.0);
  d.tilt_sigma_deg = t.number_or("tilt_sigma_deg", d.tilt_sigma_deg, 0.0, 10.0);
  if (t.has("wind_speed_m_s")) {
    const std::vector<double> w = t.numbers("wind_speed_m_s", 2, 2, 0.0, 20.0);
    if (w[1] < w[0]) {
      t.fail("wind_speed_m_s", "needs [lo, hi] with lo <= hi");
    }
    d.wind_speed_m_s = {w[0], w[1]};
  }
  d.wind_direction_deg = t.number_or("wind_direction_deg", d.wind_direction_deg, -360.0, 360.0);
  d.wind_direction_pm_deg =
      t.number_or("wind_direction_pm_deg", d.wind_direction_pm_deg, 0.0, 180.0);
  d.gust_intensity = t.number_or("gust_intensity", d.gust_intensity, 0.0, 5.0);
  d.gust_height_m = t.number_or("gust_height_m", d.gust_height_m, 0.0, 300.0);
  d.gyro_bias_sigma_deg_s = t.number_or("gyro_bias_sigma_deg_s", 0.0, 0.0, 10.0);
  d.accel_bias_sigma_m_s2 = t.number_or("accel_bias_sigma_m_s2", 0.0, 0.0, 2.0);
  d.imu_noise_pm = fraction_or(t, "imu_noise_pm");
  d.ahrs_tilt_bias_sigma_deg = t.number_or("ahrs_tilt_bias_sigma_deg", 0.0, 0.0, 5.0);
  d.latency_pm_s = t.number_or("latency_pm_s", 0.0, 0.0, 0.5);
  d.latency_jitter_s = t.number_or("latency_jitter_s", 0.0, 0.0, 0.5);
  d.exposure_pm = fraction_or(t, "exposure_pm");
  d.lighting_pm = fraction_or(t, "lighting_pm");
  d.light_hotspot_m = t.number_or("light_hotspot_m", 0.0, 0.0, 0.05);
  d.light_brightness_pm = fraction_or(t, "light_brightness_pm");
  d.heave_amplitude_pm = fraction_or(t, "heave_amplitude_pm");
  d.roll_amplitude_pm = fraction_or(t, "roll_amplitude_pm");
  d.pitch_amplitude_pm = fraction_or(t, "pitch_amplitude_pm");
  d.deck_frequency_pm = fraction_or(t, "deck_frequency_pm");
  d.deck_random_phase = t.boolean_or("deck_random_phase", false);
  d.mass_pm = t.number_or("mass_pm", 0.0, 0.0, 0.5);
  d.thrust_pm = t.number_or("thrust_pm", 0.0, 0.0, 0.5);
  t.finish();
  return d;
}

SimSettings disperse(const SimSettings& base, const Dispersion& d, std::uint64_t seed,
                     DispersionDraw* draw) {
  SimSettings s = base;
  s.seed = seed;
  Draws r(seed);
  // The order of the draws is fixed (every quantity draws whether dispersed or not), so adding
  // a dispersion to a file changes that quantity only, not the others' values.
  const Vec3 dp = r.uniform_pm(d.position_pm_m);
  const Vec3 dv = r.normal(d.velocity_sigma_m_s);
  const double dyaw = r.uniform_pm(d.yaw_pm_deg) * kDispersionDegToRad;
  const double droll = r.normal(d.tilt_sigma_deg) * kDispersionDegToRad;
  const double dpitch = r.normal(d.tilt_sigma_deg) * kDispersionDegToRad;
  s.initial.p_TB += dp;
  s.initial.v_T += dv;
  EulerZyx e = euler_from_rotation(s.initial.q_TB.toRotationMatrix());
  e.roll_rad += droll;
  e.pitch_rad += dpitch;
  e.yaw_rad = wrap_pi(e.yaw_rad + dyaw);
  s.initial.q_TB = Eigen::Quaterniond(rotation_from_euler(e));

  const double wind_speed = r.uniform(d.wind_speed_m_s[0], d.wind_speed_m_s[1]);
  const double wind_dir =
      (d.wind_direction_deg + r.uniform_pm(d.wind_direction_pm_deg)) * kDispersionDegToRad;
  s.wind_T += Vec3(wind_speed * std::cos(wind_dir), wind_speed * std::sin(wind_dir), 0.0);
  if (d.gust_intensity > 0.0) {
    const double h = d.gust_height_m > 0.0 ? d.gust_height_m : std::max(-s.initial.p_TB.z(), 0.1);
    s.gusts = dryden_low_altitude(h, std::hypot(s.wind_T.x(), s.wind_T.y()),
                                  std::atan2(s.wind_T.y(), s.wind_T.x()), d.gust_intensity);
  }

  const Vec3 gyro_bias = r.normal3(d.gyro_bias_sigma_deg_s) * kDispersionDegToRad;
  const Vec3 accel_bias = r.normal3(d.accel_bias_sigma_m_s2);
  const double noise = 1.0 + r.uniform_pm(d.imu_noise_pm);
  // One draw per statement (a call's arguments are evaluated in an unspecified order: GCC goes
  // right to left on x86-64/i686, left to right on aarch64/armhf): y first, as x86-64 had it.
  const double ahrs_y = r.normal(d.ahrs_tilt_bias_sigma_deg);
  const double ahrs_x = r.normal(d.ahrs_tilt_bias_sigma_deg);
  const Vec2 ahrs(ahrs_x, ahrs_y);
  s.imu.gyro_bias_rad_s += gyro_bias;
  s.imu.accel_bias_m_s2 += accel_bias;
  s.imu.gyro_noise_rad_s_rthz *= noise;
  s.imu.accel_noise_m_s2_rthz *= noise;
  s.imu.ahrs_tilt_bias_rad += ahrs * kDispersionDegToRad;

  s.camera_latency_s = std::max(0.0, s.camera_latency_s + r.uniform_pm(d.latency_pm_s));
  if (d.latency_jitter_s > 0.0) {
    s.camera_latency_jitter_s = d.latency_jitter_s;
  }
  s.exposure_s *= 1.0 + r.uniform_pm(d.exposure_pm);
  s.exposure_gain *= 1.0 + r.uniform_pm(d.lighting_pm);
  const std::uint64_t light_seed = render::mix64(seed ^ 0x6c69676874ULL);
  if (d.light_hotspot_m > 0.0 || d.light_brightness_pm > 0.0) {
    s.moire_lights =
        render::random_light_appearance(light_seed, d.light_hotspot_m, d.light_brightness_pm);
  }

  disperse_components(s.deck.heave, d.heave_amplitude_pm, d.deck_frequency_pm, d.deck_random_phase,
                      r);
  disperse_components(s.deck.roll, d.roll_amplitude_pm, d.deck_frequency_pm, d.deck_random_phase,
                      r);
  disperse_components(s.deck.pitch, d.pitch_amplitude_pm, d.deck_frequency_pm, d.deck_random_phase,
                      r);

  const double mass = 1.0 + r.uniform_pm(d.mass_pm);
  const double thrust = 1.0 + r.uniform_pm(d.thrust_pm);
  s.vehicle.mass_kg *= mass;
  s.vehicle.inertia_kg_m2 *= mass;  // the same frame, heavier or lighter throughout
  s.vehicle.max_thrust_n *= thrust;
  if (s.vehicle.hover_collective() >= 0.95) {
    s.vehicle.max_thrust_n = s.vehicle.mass_kg * 9.80665 / 0.9;  // must still fly
  }
  // Released as a pilot holds it: leaning into the mean wind so that the thrust's horizontal
  // part balances the drag at zero ground speed (in rate mode centred sticks then keep that
  // attitude), the rotors at the thrust that holds this run's weight at that lean, the pilot's
  // collective (and the daemon's bumpless start) there too.
  // The acceleration that cancels the drag is a = −D·wind; in the heading frame the controller's
  // own convention (landing_controller.h) makes that pitch = −a_x/g, roll = a_y/g.
  const Vec2 drag(s.vehicle.drag_per_s.x() * s.wind_T.x(), s.vehicle.drag_per_s.y() * s.wind_T.y());
  EulerZyx trim = euler_from_rotation(s.initial.q_TB.toRotationMatrix());
  {
    const double cy = std::cos(trim.yaw_rad), sy = std::sin(trim.yaw_rad);
    const double ax = -(cy * drag.x() + sy * drag.y()), ay = -(-sy * drag.x() + cy * drag.y());
    trim.pitch_rad += std::atan2(-ax, 9.80665);
    trim.roll_rad += std::atan2(ay, 9.80665);
  }
  s.initial.q_TB = Eigen::Quaterniond(rotation_from_euler(trim));
  const double lean = std::acos(std::cos(trim.roll_rad) * std::cos(trim.pitch_rad));
  s.initial.rotor_n.fill(0.25 * s.vehicle.mass_kg * 9.80665 / std::cos(lean));
  s.trainer.pilot_sticks =
      StickCommand::neutral(std::min(0.95, s.vehicle.hover_collective() / std::cos(lean)));

  if (draw != nullptr) {
    draw->position_m = s.initial.p_TB;
    draw->velocity_m_s = s.initial.v_T;
    draw->yaw_deg = rad_to_deg(e.yaw_rad);
    draw->wind_speed_m_s = std::hypot(s.wind_T.x(), s.wind_T.y());
    draw->wind_direction_deg = rad_to_deg(std::atan2(s.wind_T.y(), s.wind_T.x()));
    draw->gust_sigma_u_m_s = s.gusts.sigma_u_m_s;
    draw->gyro_bias_deg_s = s.imu.gyro_bias_rad_s / kDispersionDegToRad;
    draw->accel_bias_m_s2 = s.imu.accel_bias_m_s2;
    draw->latency_s = s.camera_latency_s;
    draw->exposure_s = s.exposure_s;
    draw->lighting_gain = s.exposure_gain;
    draw->deck_heave_amplitude_m = largest_amplitude(s.deck.heave);
    draw->deck_roll_amplitude_deg = rad_to_deg(largest_amplitude(s.deck.roll));
    draw->deck_pitch_amplitude_deg = rad_to_deg(largest_amplitude(s.deck.pitch));
    draw->mass_kg = s.vehicle.mass_kg;
    draw->max_thrust_n = s.vehicle.max_thrust_n;
  }
  return s;
}

}  // namespace deckhand::sim
