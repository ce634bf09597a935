deckhand_add_test(NAME test_flight SOURCES test_flight_modes.cpp test_pilot_input.cpp
  LIBS deckhand_flight deckhand_alloc_counter)
