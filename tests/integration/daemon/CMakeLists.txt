# The daemon end to end: the pipeline in-process on a rendered dump, and `deckhand run
# --dry-run` as systemd would start it (NOTIFY_SOCKET listened to by the test).
deckhand_add_test(NAME test_daemon_pipeline
  SOURCES test_daemon_pipeline.cpp
  LIBS deckhand_wiring deckhand_pipeline deckhand_render deckhand_alloc_counter
  LABELS integration TIMEOUT 600)
deckhand_add_test(NAME test_daemon_cli
  SOURCES test_daemon_cli.cpp
  LIBS deckhand_render deckhand_geometry deckhand_targets
  LABELS integration TIMEOUT 600)
set_tests_properties(test_daemon_cli PROPERTIES ENVIRONMENT
  "DECKHAND_EXE=$<TARGET_FILE:deckhand>;DECKHAND_EMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}")
