deckhand_add_test(NAME test_tof
  SOURCES test_depth_camera.cpp test_depth_render.cpp test_deck_plane.cpp test_tof_accuracy.cpp
          test_deck_tracker.cpp test_tof_independent.cpp
  LIBS deckhand_vision_tof deckhand_render deckhand_alloc_counter)
# The per-band sweeps on independent depth frames (issue 18): ~1 min.
deckhand_add_test(NAME test_tof_sweep SOURCES test_tof_sweep.cpp
  LIBS deckhand_vision_tof deckhand_render LABELS unit slow)
