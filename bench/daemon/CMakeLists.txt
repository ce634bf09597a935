# The daemon's stages after vision, per camera frame: EKF (IMU propagation + one delayed vision
# update), flight-mode step, controller step, PPM channel mapping.
deckhand_add_bench(bench_daemon bench_daemon.cpp ppm_map.cpp)
target_link_libraries(bench_daemon PRIVATE deckhand_estimation deckhand_control deckhand_flight
                      deckhand_rc deckhand_config deckhand_core)
