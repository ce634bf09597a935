# V4L2 capture (docs/camera.md). Static, in every flavour; the libcamera backend is a separate
# dynamically linked program (libcamera/), built only when libcamera is found.
deckhand_library(deckhand_drv_camera
  formats.cpp
  probe.cpp
  raw_dump_writer.cpp
  v4l2_camera.cpp
  v4l2_io.cpp
  v4l2_setup.cpp
)
target_link_libraries(deckhand_drv_camera PUBLIC deckhand_core)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/libcamera/CMakeLists.txt)
  add_subdirectory(libcamera)
endif()
