# libFuzzer targets, one per parser. Built with clang (-fsanitize=fuzzer,address,undefined), so
# this is its own small project rather than part of the GCC build:
#   cmake -S tests/fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DDECKHAND_FUZZ=ON
# tools/run-fuzzers.sh SECONDS does that and runs each target for a bounded time.
cmake_minimum_required(VERSION 3.25)
project(deckhand_fuzz LANGUAGES CXX)
option(DECKHAND_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(NOT DECKHAND_FUZZ)
  return()
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
set(flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1
          -ffp-contract=off)
add_library(fuzz_codecs STATIC
  ${root}/src/imu/gx1_protocol.cpp ${root}/src/imu/mip_protocol.cpp
  ${root}/src/geometry/pose.cpp
  ${root}/src/dronecan/dronecan.cpp ${root}/src/dronecan/transfer.cpp
  ${root}/src/dronecan/messages.cpp ${root}/src/dronecan/node.cpp
  ${root}/src/dronecan/candump_log.cpp
  ${root}/src/telemetry/mavlink.cpp ${root}/src/telemetry/mavlink_parser.cpp
  ${root}/src/telemetry/mavlink_decode.cpp)
# The library gets the sanitizers but not the fuzzer main.
target_compile_options(fuzz_codecs PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=all -g -O1 -ffp-contract=off)
target_include_directories(fuzz_codecs PUBLIC ${root}/src ${root} SYSTEM /usr/include/eigen3)
foreach(t gx1 mip dronecan candump mavlink)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE ${flags})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${t} PRIVATE fuzz_codecs)
endforeach()
