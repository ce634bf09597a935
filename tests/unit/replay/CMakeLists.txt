deckhand_add_test(NAME test_replay
  SOURCES test_sidecars.cpp
  LIBS deckhand_replay deckhand_alloc_counter)
# Renders a short dump, replays it, and leaves it behind for the command-line test.
deckhand_add_test(NAME test_replay_render
  SOURCES test_replay_render.cpp
  LIBS deckhand_replay deckhand_render deckhand_alloc_counter)
set_tests_properties(test_replay_render PROPERTIES FIXTURES_SETUP replay_dump)
add_test(NAME replay_cli
         COMMAND ${CMAKE_COMMAND} -DDECKHAND=$<TARGET_FILE:deckhand>
                 "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                 -DDIR=${PROJECT_BINARY_DIR}/replay_fixture -DSRC=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/replay_cli.cmake)
set_tests_properties(replay_cli PROPERTIES FIXTURES_REQUIRED replay_dump LABELS integration
                     TIMEOUT 300)
