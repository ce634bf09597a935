# Closed-loop simulator (issue 9): real-time factor of `run_sim` on the hover scenarios, and its
# split into rendering, vision and the rest of the loop.
deckhand_add_bench(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE deckhand_sim)
target_compile_definitions(bench_sim PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
