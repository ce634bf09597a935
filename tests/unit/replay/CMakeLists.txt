deckhand_add_test(NAME test_replay
  SOURCES test_sidecars.cpp test_truth.cpp
  LIBS deckhand_replay deckhand_alloc_counter)
# Renders a short dump, replays it, and leaves it behind for the command-line test.
deckhand_add_test(NAME test_replay_render
  SOURCES test_replay_render.cpp
  LIBS deckhand_replay deckhand_render deckhand_alloc_counter)
set_tests_properties(test_replay_render PROPERTIES FIXTURES_SETUP replay_dump)
deckhand_add_cli_test(NAME replay_cli SCRIPT replay_cli.cmake DIR replay_fixture
                      LABELS integration TIMEOUT 300)
set_tests_properties(replay_cli PROPERTIES FIXTURES_REQUIRED replay_dump)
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
# The range camera's dump beside the main one (issue 11).
deckhand_add_test(NAME test_replay_depth
  SOURCES test_replay_depth.cpp
  LIBS deckhand_replay deckhand_render)
deckhand_add_cli_test(NAME replay_depth_cli SCRIPT replay_depth_cli.cmake DIR replay_depth_cli
                      LABELS integration TIMEOUT 300)
