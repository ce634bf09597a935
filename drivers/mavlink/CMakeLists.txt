# MAVLink transports for the companion link (src/companion/byte_link.h): one file pair each.
deckhand_library(deckhand_drv_mavlink tcp_link.cpp udp_link.cpp serial_mavlink_link.cpp
                 socket_util.cpp make_link.cpp)
target_link_libraries(deckhand_drv_mavlink PUBLIC deckhand_companion deckhand_drv_serial)
