deckhand_add_test(NAME test_companion SOURCES test_companion.cpp
  LIBS deckhand_companion deckhand_alloc_counter)
