deckhand_add_test(NAME test_replay
  SOURCES test_sidecars.cpp
  LIBS deckhand_replay deckhand_alloc_counter)
