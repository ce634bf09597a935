# Flight modes: the explicit state machine of the landing sequence.
deckhand_library(deckhand_flight flight_modes.cpp pilot_input.cpp)
target_link_libraries(deckhand_flight PUBLIC deckhand_estimation deckhand_control deckhand_config
                      deckhand_rc)
