# Speed of the H-marker detector on 752×480 GREY frames of cam-pelican (scenes from the test
# synthesiser in tests/unit/hmarker/support, so the benchmark needs DECKHAND_TESTS=ON).
if(TARGET hmarker_scenarios)
  deckhand_add_bench(bench_hmarker bench_hmarker.cpp)
  target_link_libraries(bench_hmarker PRIVATE deckhand_vision_hmarker hmarker_scenarios)
  target_compile_definitions(bench_hmarker PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
