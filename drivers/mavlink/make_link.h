#pragma once
// The transport a LinkSpec names ([autopilot] link, deckhand sitl --autopilot). Reentrant.
#include <memory>

#include "companion/byte_link.h"
#include "telemetry/autopilot_config.h"

namespace deckhand::mavlink_link {

std::unique_ptr<companion::ByteLink> make_link(const LinkSpec& spec);

}  // namespace deckhand::mavlink_link
