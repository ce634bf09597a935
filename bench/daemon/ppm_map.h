#pragma once
// The PPM mapping step for the benchmark (rc's TransmitterInputs → channel pulses), in its own
// translation unit so the benchmark's main file stays with the control types.
#include <cstdint>

namespace deckhand::bench {

// Maps normalised sticks (collective, roll, pitch, yaw) with the default [ppm] settings; returns
// the first channel's width [ns] so the work cannot be optimised away. Not reentrant (one static
// mapper).
std::int64_t map_to_ppm(double collective, double roll, double pitch, double yaw);

}  // namespace deckhand::bench
