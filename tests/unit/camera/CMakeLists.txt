deckhand_add_test(NAME test_camera
  SOURCES test_camera_logic.cpp test_v4l2_camera.cpp fake_v4l2_device.cpp
  LIBS deckhand_drv_camera deckhand_core deckhand_alloc_counter)

# The libcamera flavour (built only when libcamera-dev is present; see docs/camera.md).
if(TARGET deckhand-libcamera)
  add_test(NAME libcamera_no_cameras
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/libcamera_no_cameras.sh
                   $<TARGET_FILE:deckhand-libcamera>
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(libcamera_no_cameras PROPERTIES LABELS unit TIMEOUT 60)
endif()
