# Image files for the first-hour commands (`deckhand detect`, `deckhand target measure`): JPEG,
# PNG and PGM in, PNG out, and the overlay drawing. The codecs are Debian's stb headers
# (libstb-dev: stb_image, stb_image_write, stb_easy_font; public domain / MIT), compiled into one
# translation unit of this library: plain C with no dependencies, so every flavour (static
# x86-64, aarch64, armhf, i686) builds them with its own compiler. The cross compilers do not
# search /usr/include, so the header folder is found here and given to that one file only.
find_path(DECKHAND_STB_DIR stb_image.h PATHS /usr/include/stb NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
if(NOT DECKHAND_STB_DIR)
  message(FATAL_ERROR "stb headers not found in /usr/include/stb: install libstb-dev (tools/deps/build.txt)")
endif()
deckhand_library(deckhand_imageio image_file.cpp overlay.cpp stb_impl.cpp)
target_link_libraries(deckhand_imageio PUBLIC deckhand_core deckhand_geometry)
target_include_directories(deckhand_imageio SYSTEM PRIVATE ${DECKHAND_STB_DIR})
# Third-party C in one unit: its own warnings are not ours, and it never joins a unity batch.
set_source_files_properties(stb_impl.cpp PROPERTIES COMPILE_OPTIONS "-w" SKIP_UNITY_BUILD_INCLUSION ON)
