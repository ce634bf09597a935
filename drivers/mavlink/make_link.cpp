#include "drivers/mavlink/make_link.h"

#include "drivers/mavlink/serial_mavlink_link.h"
#include "drivers/mavlink/tcp_link.h"
#include "drivers/mavlink/udp_link.h"

namespace deckhand::mavlink_link {

std::unique_ptr<companion::ByteLink> make_link(const LinkSpec& s) {
  switch (s.kind) {
    case LinkKind::kTcp: return std::make_unique<TcpLink>(s.host, s.port);
    case LinkKind::kUdpListen: return std::make_unique<UdpLink>(s.host, s.port, true);
    case LinkKind::kUdpOut: return std::make_unique<UdpLink>(s.host, s.port, false);
    case LinkKind::kSerial: return std::make_unique<SerialMavlinkLink>(s.device, s.baud);
  }
  return nullptr;
}

}  // namespace deckhand::mavlink_link
