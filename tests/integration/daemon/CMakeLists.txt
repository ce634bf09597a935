# The daemon end to end: the pipeline in-process on a rendered dump, and `deckhand run
# --dry-run` as systemd would start it (NOTIFY_SOCKET listened to by the test).
deckhand_add_test(NAME test_daemon_pipeline
  SOURCES test_daemon_pipeline.cpp
  LIBS deckhand_wiring deckhand_pipeline deckhand_render deckhand_vision_tof deckhand_alloc_counter
  LABELS integration TIMEOUT 600)
deckhand_add_test(NAME test_daemon_cli
  SOURCES test_daemon_cli.cpp
  LIBS deckhand_render deckhand_geometry deckhand_targets
  LABELS integration TIMEOUT 600)
set_tests_properties(test_daemon_cli PROPERTIES ENVIRONMENT
  "DECKHAND_EXE=$<TARGET_FILE:deckhand>;DECKHAND_EMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}")
# Bad input to `deckhand run` (issue 10's fault list): config errors, missing, cut and
# wrong-format dumps, missing hardware — each a clear one-line error (or a warning that keeps
# the good part) and the documented exit status.
deckhand_add_cli_test(NAME daemon_run_faults SCRIPT daemon_run_faults.cmake DIR daemon_run_faults
                      LABELS integration fault TIMEOUT 300)
