deckhand_library(deckhand_pipeline flight_core.cpp heartbeat.cpp pipeline.cpp dry_run.cpp)
target_link_libraries(deckhand_pipeline PUBLIC deckhand_core deckhand_config deckhand_estimation deckhand_vision_tof
                      deckhand_control deckhand_flight deckhand_replay deckhand_vision)
# The pipeline's threads count their allocations (AllocationScope), so whatever links the
# pipeline needs the counter, whichever of its objects the linker pulls in.
target_link_libraries(deckhand_pipeline PUBLIC deckhand_alloc_counter)
