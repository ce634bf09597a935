# Hardware-free trainer-port logic: stick mapping, PPM edge timelines, SBUS frames and the
# encoder link session (whose wire codec is firmware/ppm-encoder/ppm_link.h, shared with the AVR).
deckhand_library(deckhand_rc channel_frame.cpp stick_mapper.cpp ppm_timeline.cpp sbus_codec.cpp sbus_decoder.cpp
                 encoder_link.cpp)
target_link_libraries(deckhand_rc PUBLIC deckhand_core deckhand_config)
