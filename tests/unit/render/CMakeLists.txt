deckhand_add_test(NAME test_render
  SOURCES test_det_math.cpp test_random.cpp test_ruling.cpp test_sensor.cpp test_renderer.cpp
  LIBS deckhand_render deckhand_alloc_counter)
