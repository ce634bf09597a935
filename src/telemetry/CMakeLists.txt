# Telemetry: the MAVLink v2 codec and the estimate as MAVLink messages.
deckhand_library(deckhand_telemetry mavlink.cpp nav_messages.cpp)
target_link_libraries(deckhand_telemetry PUBLIC deckhand_estimation deckhand_config)
