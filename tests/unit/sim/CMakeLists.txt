# The closed-loop simulator's models (issue 9).
deckhand_add_test(NAME test_sim SOURCES test_vehicle.cpp test_imu_deck.cpp test_trainer_link.cpp
  test_imu_wire.cpp
  LIBS deckhand_sim deckhand_alloc_counter)
# The loop: the flight core flying the simulated vehicle by the rendered camera (seconds of
# rendering per case: slow).
deckhand_add_test(NAME test_sim_loop SOURCES test_sim_loop.cpp LIBS deckhand_sim LABELS unit slow
  TIMEOUT 600)
deckhand_add_cli_test(NAME sim_cli SCRIPT sim_cli.cmake DIR sim_cli LABELS integration slow
                      TIMEOUT 600)
# --plot through tools/plot-sim.py (needs python3-matplotlib, tools/deps/recording.txt).
deckhand_add_cli_test(NAME sim_plot SCRIPT sim_plot.cmake DIR sim_plot LABELS integration slow
                      TIMEOUT 600)
# The failsafe scenarios (target loss, camera stall, IMU dropout, noisy IMU) from their files.
deckhand_add_test(NAME test_sim_scenarios SOURCES test_sim_scenarios.cpp LIBS deckhand_sim
  LABELS unit slow TIMEOUT 600)
# The moving deck on H-1: hover over the pitching deck, landing in a predicted lull.
deckhand_add_test(NAME test_sim_deck SOURCES test_sim_deck.cpp LIBS deckhand_sim
  LABELS unit slow TIMEOUT 900)
# Campaigns (issue 20): gusts, dispersion draws, percentiles, goals, the summary's formats.
deckhand_add_test(NAME test_campaign SOURCES test_campaign.cpp LIBS deckhand_sim)
# `deckhand sim --runs`: a 4-run campaign on 1 and 2 jobs gives byte-identical summaries and
# CSVs; bad option combinations are refused before the work.
deckhand_add_cli_test(NAME campaign_cli SCRIPT campaign_cli.cmake DIR campaign_cli
                      LABELS integration slow TIMEOUT 600)
