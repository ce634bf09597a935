deckhand_add_test(NAME test_imu_codec
  SOURCES test_gx1_protocol.cpp test_mip_protocol.cpp test_device_clock.cpp test_imu_config.cpp
  LIBS deckhand_imu deckhand_alloc_counter)
