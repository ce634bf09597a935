deckhand_add_test(NAME test_daemon SOURCES test_sd_notify.cpp test_heartbeat.cpp
  LIBS deckhand_drv_systemd deckhand_pipeline)
