# bench_accuracy: AO error against the fixtures' exact answers versus bake seconds and rays
# Prints a Markdown table and writes a CSV; not a test.
add_executable(bench_accuracy ${CMAKE_CURRENT_SOURCE_DIR}/bench_accuracy.c)
target_link_libraries(bench_accuracy PRIVATE libmaskbake mb_fixtures)
