deckhand_add_test(NAME test_control
  SOURCES test_discrete.cpp test_step_response.cpp test_control_config.cpp
  LIBS deckhand_control deckhand_alloc_counter)
