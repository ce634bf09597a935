# The closed-loop simulator's models (issue 9).
deckhand_add_test(NAME test_sim SOURCES test_vehicle.cpp test_imu_deck.cpp test_trainer_link.cpp
  LIBS deckhand_sim deckhand_alloc_counter)
