deckhand_add_test(NAME test_replay
  SOURCES test_sidecars.cpp test_truth.cpp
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
# Soak (issue 10): RSS flat over a --loop replay. The short form runs in every suite (ASan
# too); the million-frame form is `slow`.
deckhand_add_test(NAME test_replay_soak
  SOURCES test_replay_soak.cpp
  LIBS deckhand_replay deckhand_render)
set_tests_properties(test_replay_soak PROPERTIES
  ENVIRONMENT "GTEST_FILTER=ReplaySoak.Short")
add_test(NAME test_replay_soak_million COMMAND test_replay_soak --gtest_filter=ReplaySoak.MillionFrames)
add_test(NAME test_replay_soak_measured COMMAND test_replay_soak --gtest_filter=ReplaySoak.MeasuredFrames)
set_tests_properties(test_replay_soak_million test_replay_soak_measured PROPERTIES
  LABELS "unit;slow" TIMEOUT 3600)
