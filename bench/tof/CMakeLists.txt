# Deck-plane fit on the range camera's frame (issue 11: < 1 ms on 165×120, one core).
deckhand_add_bench(bench_tof bench_tof.cpp)
target_link_libraries(bench_tof PRIVATE deckhand_vision_tof deckhand_render)
target_compile_definitions(bench_tof PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
