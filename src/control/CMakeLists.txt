# Control: the paper's loops (PID z and yaw, lead x–θ and y–φ) and the StickCommand the PPM
# mapper consumes.
deckhand_library(deckhand_control discrete.cpp landing_controller.cpp disturbance_observer.cpp)
target_link_libraries(deckhand_control PUBLIC deckhand_estimation deckhand_config)
