# The closed-loop simulator's models (issue 9).
deckhand_add_test(NAME test_sim SOURCES test_vehicle.cpp test_imu_deck.cpp test_trainer_link.cpp
  LIBS deckhand_sim deckhand_alloc_counter)
# The loop: the flight core flying the simulated vehicle by the rendered camera (seconds of
# rendering per case: slow).
deckhand_add_test(NAME test_sim_loop SOURCES test_sim_loop.cpp LIBS deckhand_sim LABELS unit slow
  TIMEOUT 600)
deckhand_add_cli_test(NAME sim_cli SCRIPT sim_cli.cmake DIR sim_cli LABELS integration slow
                      TIMEOUT 600)
