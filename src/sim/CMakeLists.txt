# The closed-loop simulator's models (issue 9): vehicle, IMU, moving deck, trainer path.
deckhand_library(deckhand_sim vehicle.cpp vehicle_file.cpp imu_model.cpp deck_motion.cpp
                 trainer_link.cpp sim_loop.cpp scenario_file.cpp sim_metrics.cpp imu_wire.cpp
                 gust_model.cpp dispersion.cpp goals.cpp campaign.cpp campaign_report.cpp)
target_link_libraries(deckhand_sim PUBLIC deckhand_geometry deckhand_control deckhand_config
                      deckhand_render deckhand_rc deckhand_pipeline deckhand_replay deckhand_imu)
