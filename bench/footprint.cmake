# bench_footprint: normal-variance smoothness error against the exact answer versus footprint
# positions a texel, on sub-texel bumps, with the old 4 x 4 grid as the baseline. Not a test.
add_executable(bench_footprint ${CMAKE_CURRENT_SOURCE_DIR}/bench_footprint.c)
target_include_directories(bench_footprint PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_footprint PRIVATE libmaskbake mb_fixtures mb_bench_demo_files)
