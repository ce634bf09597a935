deckhand_add_test(NAME test_serial SOURCES test_serial_port.cpp test_serial_link.cpp
  LIBS deckhand_drv_serial deckhand_alloc_counter)
