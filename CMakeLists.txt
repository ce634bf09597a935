cmake_minimum_required(VERSION 3.25)
project(deckhand VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Vision landing daemon for quadrotors: moire and H-marker pose, EKF, trainer-port PPM")

# ---- Options -------------------------------------------------------------------------------
option(DECKHAND_STATIC "Link the deckhand binary fully statically (off only for sanitizer builds)" ON)
option(DECKHAND_TESTS "Build the test suite" ON)
option(DECKHAND_BENCH "Build the Google Benchmark programs in bench/" OFF)
option(DECKHAND_UNITY_TESTS "Compile each test program as one translation unit" ON)
set(DECKHAND_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread' (TSan)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_program(CCACHE ccache)
if(CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE})
endif()

include(cmake/Deckhand.cmake)

# ---- Third-party: header-only from Debian, GoogleTest from Debian's sources ------------------
deckhand_host_headers()
if(DECKHAND_TESTS)
  enable_testing()
  # Built from /usr/src/googletest with whatever compiler this flavour uses, so the cross
  # flavours get ARM / i686 gtest without a sysroot package.
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL SYSTEM)
endif()

# Host-only extras: OpenCV as an independent numerical reference in tests, Google Benchmark.
set(DECKHAND_HAVE_OPENCV OFF)
if(NOT CMAKE_CROSSCOMPILING AND DECKHAND_TESTS)
  find_package(OpenCV QUIET COMPONENTS core imgproc calib3d imgcodecs)
  if(OpenCV_FOUND)
    set(DECKHAND_HAVE_OPENCV ON)
  endif()
endif()

# ---- The project -------------------------------------------------------------------------
deckhand_project_flags()
add_subdirectory(src)
add_subdirectory(drivers)
# The executable links every project library (declared with deckhand_library).
get_property(DECKHAND_ALL_LIBRARIES GLOBAL PROPERTY DECKHAND_LIBRARIES)
target_link_libraries(deckhand_cli_deps INTERFACE ${DECKHAND_ALL_LIBRARIES})
# Install rules and the per-architecture .deb (docs/packaging.md); before tests/, whose
# packaging tests use its variables.
include(cmake/Packaging.cmake)
if(DECKHAND_TESTS)
  add_subdirectory(tests)
endif()
if(DECKHAND_BENCH)
  add_subdirectory(bench)
endif()
