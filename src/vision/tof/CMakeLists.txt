# Deck plane from a time-of-flight depth camera (issue 11, Lin et al.'s range camera).
# Hardware-free; fit() does not allocate (tests/unit/tof checks it).
deckhand_library(deckhand_vision_tof depth_roi.cpp deck_plane.cpp deck_tracker.cpp)
target_link_libraries(deckhand_vision_tof PUBLIC deckhand_geometry deckhand_targets deckhand_core)
