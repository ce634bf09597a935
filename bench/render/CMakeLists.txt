deckhand_add_bench(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE deckhand_render)
target_compile_definitions(bench_render PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
