deckhand_add_test(NAME test_artwork SOURCES test_artwork.cpp LIBS deckhand_artwork)
add_test(NAME deckhand_target_artwork
  COMMAND deckhand target artwork --target ${PROJECT_SOURCE_DIR}/config/targets/h1.toml
          --scale 10 --out-dir ${CMAKE_CURRENT_BINARY_DIR}/artwork)
set_tests_properties(deckhand_target_artwork PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "h1-marker-x10.svg")
