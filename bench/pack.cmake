# bench_pack_write: time and peak memory of streamed image writes per format.
# Not a test.
add_executable(bench_pack_write ${CMAKE_CURRENT_SOURCE_DIR}/bench_pack_write.c)
target_include_directories(bench_pack_write PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_pack_write PRIVATE libmaskbake)
