deckhand_add_test(NAME test_estimation
  SOURCES test_det_math.cpp test_error_state_ekf.cpp test_delayed_fusion.cpp
          test_per_axis_filter.cpp test_estimator_inputs.cpp test_ekf_config.cpp
          test_deck_fusion.cpp
  LIBS deckhand_estimation deckhand_alloc_counter)
# 50 seeded runs per filter: NEES/NIS consistency and the accuracy table (docs/accuracy.md).
deckhand_add_test(NAME test_estimation_consistency
  SOURCES test_consistency.cpp
  LIBS deckhand_estimation
  LABELS unit slow)
# The moving deck's tilt: levelling, interpolation, prediction (src/estimation/deck_observer).
deckhand_add_test(NAME test_deck_observer
  SOURCES test_deck_observer.cpp
  LIBS deckhand_estimation deckhand_alloc_counter)
