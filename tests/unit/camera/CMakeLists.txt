deckhand_add_test(NAME test_camera
  SOURCES test_camera_logic.cpp test_v4l2_camera.cpp fake_v4l2_device.cpp
  LIBS deckhand_drv_camera deckhand_core deckhand_alloc_counter)
