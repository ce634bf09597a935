#pragma once
// Opens the emitter [ppm] asks for (the board decides the backend by data). Start-up only.
#include <memory>
#include <string>

#include "config/ppm_config.h"
#include "drivers/ppm/ppm_emitter.h"

namespace deckhand {

// nullptr with a one-line `error` naming the device on failure. `device` overrides
// config.device when not empty.
std::unique_ptr<PpmEmitter> make_emitter(const PpmConfig& config, std::string* error);

}  // namespace deckhand
