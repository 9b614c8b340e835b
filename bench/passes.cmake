# bench_passes: rays and seconds of each bake pass on the demo sculpt (fixtures/demo). Not a test.
add_library(mb_bench_demo_files STATIC ${CMAKE_CURRENT_SOURCE_DIR}/demo_files.c)
target_include_directories(mb_bench_demo_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mb_bench_demo_files PUBLIC libmaskbake)
add_executable(bench_passes ${CMAKE_CURRENT_SOURCE_DIR}/bench_passes.c)
target_link_libraries(bench_passes PRIVATE mb_bench_demo_files)
