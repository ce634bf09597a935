deckhand_library(deckhand_drv_imu imu_driver.cpp gx1_driver.cpp mip_driver.cpp imu_csv.cpp imu_reader.cpp)
target_link_libraries(deckhand_drv_imu PUBLIC deckhand_imu deckhand_drv_serial)
