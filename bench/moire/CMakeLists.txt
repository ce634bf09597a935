# Moiré estimator: speed (Google Benchmark) and the Table 1 accuracy program (plain executable).
add_executable(moire_accuracy moire_accuracy.cpp)
target_link_libraries(moire_accuracy PRIVATE deckhand_vision_moire deckhand_render)
target_compile_definitions(moire_accuracy PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(moire_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/moire_probe.cpp)  # local scratch, never committed
  add_executable(moire_probe moire_probe.cpp)
  target_link_libraries(moire_probe PRIVATE deckhand_vision_moire deckhand_render)
  target_compile_definitions(moire_probe PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

deckhand_add_bench(bench_moire bench_moire.cpp)
target_link_libraries(bench_moire PRIVATE deckhand_vision_moire deckhand_render deckhand_alloc_counter)
target_compile_definitions(bench_moire PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
