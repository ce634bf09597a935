# Google Benchmark programs (host only). Results and the machine go in docs/performance.md;
# tools/run-benchmarks.sh runs them all and regenerates that file.
find_package(benchmark REQUIRED)

function(deckhand_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE benchmark::benchmark benchmark::benchmark_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

deckhand_add_bench(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE deckhand_core)

file(GLOB extra_bench_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${extra_bench_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
