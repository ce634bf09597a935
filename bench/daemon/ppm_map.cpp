#include "bench/daemon/ppm_map.h"

#include "config/ppm_config.h"
#include "rc/stick_mapper.h"

namespace deckhand::bench {

std::int64_t map_to_ppm(double collective, double roll, double pitch, double yaw) {
  static StickMapper mapper(default_ppm_config());
  static ChannelFrame frame;
  TransmitterInputs c;
  c.collective = collective;
  c.roll = roll;
  c.pitch = pitch;
  c.yaw = yaw;
  c.armed = true;
  mapper.map(c, frame);
  return frame.width_ns[0];
}

}  // namespace deckhand::bench
