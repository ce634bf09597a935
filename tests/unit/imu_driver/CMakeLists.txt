deckhand_add_test(NAME test_imu_driver
  SOURCES test_gx1_driver.cpp test_mip_driver.cpp test_imu_csv.cpp test_imu_reader.cpp
  LIBS deckhand_drv_imu deckhand_alloc_counter
  LABELS integration)
