deckhand_add_test(NAME test_tof
  SOURCES test_depth_camera.cpp test_depth_render.cpp test_deck_plane.cpp test_tof_accuracy.cpp
          test_deck_tracker.cpp
  LIBS deckhand_vision_tof deckhand_render deckhand_alloc_counter)
