# Nested targets (issue 20): the nested estimator's time per frame beside the reference.
deckhand_add_bench(bench_nested bench_nested.cpp)
target_link_libraries(bench_nested PRIVATE deckhand_replay deckhand_vision_nested deckhand_render)
target_compile_definitions(bench_nested PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
