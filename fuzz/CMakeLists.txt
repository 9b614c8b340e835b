# libFuzzer executables fuzz_NAME for every target of targets.cmake, plus mb_fuzz_seeds (the
# seed corpus generator). Only with -DMB_FUZZ=ON and clang: the top level then compiles the
# whole library with -fsanitize=fuzzer-no-link,address,undefined. scripts/fuzz.sh drives it.
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)

add_library(mb_fuzz_util STATIC ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_util.c)
target_include_directories(mb_fuzz_util PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mb_fuzz_util PUBLIC libmaskbake)

foreach(name ${MB_FUZZ_TARGETS})
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.c)
  target_link_libraries(fuzz_${name} PRIVATE mb_fuzz_util)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

if(NOT TARGET mb_fuzz_seeds)  # tests/regressions.cmake builds it too when tests are on
  add_executable(mb_fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.c)
  target_link_libraries(mb_fuzz_seeds PRIVATE mb_fixtures)
endif()

# The rasterizer's cost is loops over texels, whose integer compares trace-cmp would report to
# libFuzzer on every iteration (half the run time), while its branches are what coverage needs:
# edge coverage only, which made fuzz_raster 2.5 times as fast (1,000 -> 2,500 exec/s).
set_source_files_properties(${CMAKE_SOURCE_DIR}/bake/raster.c TARGET_DIRECTORY libmaskbake
  PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/fuzz_raster.c
  PROPERTIES COMPILE_OPTIONS -fno-sanitize-coverage=trace-cmp)
