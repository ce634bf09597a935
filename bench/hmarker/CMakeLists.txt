# H-marker detector: speed (Google Benchmark) and the accuracy-table program (plain executable).
# Both use the scenario library of tests/unit/hmarker (needs DECKHAND_TESTS=ON).
if(TARGET hmarker_scenarios)
  deckhand_add_bench(bench_hmarker bench_hmarker.cpp)
  target_link_libraries(bench_hmarker PRIVATE deckhand_vision_hmarker hmarker_scenarios
                        deckhand_alloc_counter)
  target_compile_definitions(bench_hmarker PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

  add_executable(hmarker_accuracy hmarker_accuracy.cpp)
  target_link_libraries(hmarker_accuracy PRIVATE deckhand_vision_hmarker hmarker_scenarios)
  target_compile_definitions(hmarker_accuracy PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(hmarker_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

  # Issue 18: errors against σ per frame, in order, shuffled or reset (docs/hmarker.md).
  add_executable(hmarker_integrity hmarker_integrity.cpp)
  target_link_libraries(hmarker_integrity PRIVATE deckhand_vision_hmarker hmarker_scenarios)
  target_compile_definitions(hmarker_integrity PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(hmarker_integrity PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()
