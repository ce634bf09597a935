# Nested targets (issue 20): target files, renderer, handover and estimator on renders.
# Developer tool (not a test): accuracy per altitude band, nested or one marker alone.
add_executable(nested_devtool nested_devtool.cpp)
target_link_libraries(nested_devtool PRIVATE deckhand_replay deckhand_vision_nested deckhand_render)
target_compile_definitions(nested_devtool PRIVATE DECKHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The parts without images: target files, frames, handover, the estimator's choices, artwork.
# With the nested frames' golden hashes: the architecture-sensitive part, in the cross set.
deckhand_add_test(NAME test_nested
  SOURCES test_nested.cpp test_nested_artwork.cpp test_nested_golden.cpp
  LIBS deckhand_replay deckhand_vision_nested deckhand_render deckhand_artwork
       deckhand_alloc_counter)

# On renders: the inner marker drawn, the markers ignoring each other, no allocation, goldens.
deckhand_add_test(NAME test_nested_render
  SOURCES test_nested_render.cpp
  LIBS deckhand_replay deckhand_vision_nested deckhand_render deckhand_alloc_counter)

# The accuracy sweeps, the handover crossed down and up, shuffled frames (renders: slow).
deckhand_add_test(NAME test_nested_accuracy LABELS unit slow TIMEOUT 900
  SOURCES test_nested_accuracy.cpp
  LIBS deckhand_replay deckhand_vision_nested deckhand_render)

# The command line: reference targets' dumps and replays against digests recorded on main,
# the nested targets replayed end to end, the artwork (host only: the H estimator's libm calls
# are not promised to give the same bits under every emulated flavour; slow: release only).
deckhand_add_cli_test(NAME nested_cli SCRIPT nested_cli.cmake DIR nested_cli
                      LABELS integration host-only slow TIMEOUT 600)
