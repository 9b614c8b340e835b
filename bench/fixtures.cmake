# bench_fixtures: build time and memory of the large procedural fixtures.
# Not a test.
add_executable(bench_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/bench_fixtures.c)
target_link_libraries(bench_fixtures PRIVATE libmaskbake mb_fixtures)
