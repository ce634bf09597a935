#include "sim/vehicle_file.h"

namespace deckhand::sim {
namespace {

constexpr double kDegToRad = deg_to_rad(1.0);

}  // namespace

Vec3 read_vec3_or(TableReader& t, const char* key, const Vec3& fallback, double min, double max) {
  if (!t.has(key)) {
    return fallback;
  }
  const std::vector<double> v = t.numbers(key, 3, 3, min, max);
  return {v[0], v[1], v[2]};
}

VehicleParams read_vehicle(TableReader& root) {
  VehicleParams p;
  p.name = root.string_or("name", p.name);
  p.mass_kg = root.number_or("mass_kg", p.mass_kg, 0.01, 100.0);
  p.inertia_kg_m2 = read_vec3_or(root, "inertia_kg_m2", p.inertia_kg_m2, 1e-6, 100.0);
  p.arm_m = root.number_or("arm_m", p.arm_m, 0.01, 5.0);
  p.rotor_inertia_kg_m2 = root.number_or("rotor_inertia_kg_m2", p.rotor_inertia_kg_m2, 0.0, 1.0);
  p.max_thrust_n = root.number_or("max_thrust_n", p.max_thrust_n, 0.1, 10000.0);
  if (p.max_thrust_n <= p.mass_kg * 9.80665) {
    root.fail("max_thrust_n", "cannot lift the vehicle's weight (mass_kg × g)");
  }
  p.max_rotor_speed_rad_s =
      root.number_or("max_rotor_speed_rad_s", p.max_rotor_speed_rad_s, 1.0, 1e5);
  p.yaw_torque_per_thrust_m =
      root.number_or("yaw_torque_per_thrust_m", p.yaw_torque_per_thrust_m, 1e-4, 1.0);
  p.motor_time_constant_s =
      root.number_or("motor_time_constant_s", p.motor_time_constant_s, 1e-4, 2.0);
  p.drag_per_s = read_vec3_or(root, "drag_per_s", p.drag_per_s, 0.0, 100.0);
  p.rotor_radius_m = root.number_or("rotor_radius_m", p.rotor_radius_m, 0.005, 5.0);
  if (auto s = root.optional_table("stabilisation")) {
    const std::string mode = s->choice_or("mode", "rate", {"rate", "angle"});
    p.stabilisation = mode == "angle" ? Stabilisation::kAngle : Stabilisation::kRate;
    p.full_rate_rad_s =
        s->number_or("full_rate_deg_s", p.full_rate_rad_s / kDegToRad, 1.0, 2000.0) * kDegToRad;
    p.full_angle_rad =
        s->number_or("full_angle_deg", p.full_angle_rad / kDegToRad, 1.0, 80.0) * kDegToRad;
    p.full_yaw_rate_rad_s =
        s->number_or("full_yaw_rate_deg_s", p.full_yaw_rate_rad_s / kDegToRad, 1.0, 2000.0) *
        kDegToRad;
    p.rate_bandwidth_rad_s =
        s->number_or("rate_bandwidth_rad_s", p.rate_bandwidth_rad_s, 0.5, 500.0);
    p.angle_bandwidth_rad_s =
        s->number_or("angle_bandwidth_rad_s", p.angle_bandwidth_rad_s, 0.1, 100.0);
    s->finish();
  }
  root.finish();
  return p;
}

VehicleParams load_vehicle_file(const std::string& path) {
  TomlDocument doc = TomlDocument::load(path);
  TableReader root = doc.root();
  return read_vehicle(root);
}

}  // namespace deckhand::sim
