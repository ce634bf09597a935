# Companion mode (docs/autopilot.md): the link to an autopilot over MAVLink (AutopilotLink),
# geodetic → NED and the simulator's truth, and the SITL mission. Hardware-free: transports are
# drivers/mavlink/.
deckhand_library(deckhand_companion autopilot_link.cpp geodetic.cpp mission.cpp sighting_log.cpp
                 truth_camera.cpp truth_smoother.cpp)
target_link_libraries(deckhand_companion PUBLIC deckhand_telemetry deckhand_core deckhand_geometry
                      deckhand_estimation
                      deckhand_render deckhand_pipeline deckhand_targets)
