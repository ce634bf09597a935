# Telemetry: the MAVLink v2 codec (encoder, parser, decoder), the autopilot's clock against
# ours, and the estimate as MAVLink messages.
deckhand_library(deckhand_telemetry mavlink.cpp mavlink_parser.cpp mavlink_decode.cpp
                 clock_sync.cpp nav_messages.cpp landing_target.cpp)
target_link_libraries(deckhand_telemetry PUBLIC deckhand_estimation deckhand_config)
