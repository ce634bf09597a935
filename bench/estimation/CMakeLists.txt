# EKF predict/update, delayed-fusion replay, controller and flight-mode step, MAVLink encoding.
deckhand_add_bench(bench_estimation bench_estimation.cpp)
target_link_libraries(bench_estimation PRIVATE deckhand_estimation deckhand_control deckhand_flight
                      deckhand_telemetry)
# The synthetic flight of the estimator tests.
target_include_directories(bench_estimation PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/estimation)
