# bench_passes: rays and seconds of each bake pass on the demo sculpt (fixtures/demo). Not a test.
add_executable(bench_passes ${CMAKE_CURRENT_SOURCE_DIR}/bench_passes.c)
target_link_libraries(bench_passes PRIVATE libmaskbake)
