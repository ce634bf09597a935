# State estimation: error-state EKF and the per-axis baseline, delayed fusion, the estimator
# front the daemon's estimator thread runs.
deckhand_library(deckhand_estimation
  chi_square.cpp
  nis.cpp
  deck_observer.cpp
  error_state_ekf.cpp
  per_axis_filter.cpp
  state_estimator.cpp
)
target_link_libraries(deckhand_estimation PUBLIC deckhand_core deckhand_geometry deckhand_vision)
