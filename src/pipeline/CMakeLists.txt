deckhand_library(deckhand_pipeline heartbeat.cpp pipeline.cpp dry_run.cpp)
target_link_libraries(deckhand_pipeline PUBLIC deckhand_core deckhand_config deckhand_estimation deckhand_vision_tof
                      deckhand_control deckhand_flight deckhand_replay deckhand_vision)
