# The daemon's wiring (deckhand run): concrete sources and sinks over drivers/. The cmd_*.cpp
# files here are compiled into the executable by src/cli/CMakeLists.txt, not into this library.
deckhand_library(deckhand_wiring daemon.cpp run_checks.cpp sinks.cpp telemetry_udp.cpp sitl_run.cpp)
target_link_libraries(deckhand_wiring PUBLIC deckhand_pipeline deckhand_drv_camera deckhand_drv_can deckhand_drv_imu deckhand_drv_serial deckhand_rc
                      deckhand_drv_ppm deckhand_drv_systemd deckhand_recording deckhand_replay
                      deckhand_telemetry deckhand_companion deckhand_drv_mavlink)
