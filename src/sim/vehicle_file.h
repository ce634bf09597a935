#pragma once
// Vehicle files (config/vehicles/*.toml): the simulated quadrotor's parameters, in SI units
// except angles and angular rates of the stabilisation, which are in degrees as in the daemon's
// [control] section. Every key is optional (the Pelican class is the default); unknown keys and
// out-of-range values are errors naming the file, line and key.
#include <string>

#include "config/toml_reader.h"
#include "sim/vehicle.h"

namespace deckhand::sim {

VehicleParams read_vehicle(TableReader& root);
// `key = [x, y, z]` with each value in [min, max], or `fallback` when absent (scenario files too).
Vec3 read_vec3_or(TableReader& t, const char* key, const Vec3& fallback, double min, double max);
VehicleParams load_vehicle_file(const std::string& path);

}  // namespace deckhand::sim
