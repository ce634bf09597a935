deckhand_add_test(NAME test_recorder
  SOURCES test_recorder.cpp test_record_replay.cpp
  LIBS deckhand_recording deckhand_replay deckhand_render deckhand_alloc_counter)
