# libcamera backend: a separate, dynamically linked program (libcamera dlopen()s its IPA
# modules, which a static binary cannot). Built on the host flavours when libcamera-dev is
# installed; the static deckhand never links it (docs/camera.md).
if(CMAKE_CROSSCOMPILING)
  return()
endif()
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(LIBCAMERA QUIET IMPORTED_TARGET libcamera)
endif()
if(NOT LIBCAMERA_FOUND)
  message(STATUS "libcamera backend: libcamera-dev not found, deckhand-libcamera not built")
  return()
endif()
message(STATUS "libcamera backend: libcamera ${LIBCAMERA_VERSION}, building deckhand-libcamera")
add_executable(deckhand-libcamera main.cpp libcamera_camera.cpp)
target_link_libraries(deckhand-libcamera PRIVATE PkgConfig::LIBCAMERA deckhand_drv_camera
                      deckhand_core deckhand_thirdparty)
target_include_directories(deckhand-libcamera PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(deckhand-libcamera PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
