#pragma once
// The PPM mapping step for the benchmark, in its own translation unit: rc/stick_mapper.h and
// control/stick_command.h both declare deckhand::StickCommand, so no file may include both.
#include <cstdint>

namespace deckhand::bench {

// Maps normalised sticks (collective, roll, pitch, yaw) with the default [ppm] settings; returns
// the first channel's width [ns] so the work cannot be optimised away. Not reentrant (one static
// mapper).
std::int64_t map_to_ppm(double collective, double roll, double pitch, double yaw);

}  // namespace deckhand::bench
