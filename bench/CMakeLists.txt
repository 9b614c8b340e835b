# Benchmarks: built with the project, run by scripts/bench.sh (never by ctest's default labels).
file(GLOB MB_BENCH_FRAGMENTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(fragment ${MB_BENCH_FRAGMENTS})
  include(${fragment})
endforeach()
