# Trainer-port emitters: the PPM encoder and SBUS over a serial port, GPIO bit-banging through
# the GPIO character device, a timeline file; the real-time sender thread that drives them.
deckhand_library(deckhand_drv_ppm byte_stream.cpp serial_stream.cpp file_emitter.cpp
                 encoder_emitter.cpp sbus_emitter.cpp gpio_line.cpp gpio_emitter.cpp
                 make_emitter.cpp ppm_sender.cpp)
target_link_libraries(deckhand_drv_ppm PUBLIC deckhand_rc deckhand_drv_serial deckhand_core)
