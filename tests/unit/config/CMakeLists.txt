deckhand_add_test(NAME test_config SOURCES test_toml_reader.cpp test_daemon_config.cpp
          test_camera_config.cpp
  LIBS deckhand_config)
