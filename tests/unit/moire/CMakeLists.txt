# Unit tests of the parts (no images), then the estimator on renderer frames.
deckhand_add_test(NAME test_moire
  SOURCES test_fixed_point.cpp test_phase_dft.cpp test_refraction.cpp test_planar_pose.cpp
  LIBS deckhand_vision_moire deckhand_alloc_counter)
deckhand_add_test(NAME test_moire_render
  SOURCES test_moire_render.cpp
  LIBS deckhand_vision_moire deckhand_render deckhand_alloc_counter)
deckhand_add_test(NAME test_moire_integrity
  SOURCES test_moire_integrity.cpp
  LIBS deckhand_vision_moire deckhand_render deckhand_alloc_counter)
deckhand_add_test(NAME test_moire_accuracy
  SOURCES test_moire_accuracy.cpp
  LIBS deckhand_vision_moire deckhand_render deckhand_alloc_counter
  LABELS unit slow TIMEOUT 1200)
