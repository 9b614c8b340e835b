# bench_accuracy: AO error against exact answers and converged references versus bake seconds
# and rays, per sampler, count, supersampling and adaptive target, and the price of the other
# knobs. Prints Markdown and writes CSVs (bench/accuracy.gp plots them); not a test.
add_executable(bench_accuracy ${CMAKE_CURRENT_SOURCE_DIR}/bench_accuracy.c)
target_include_directories(bench_accuracy PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_accuracy PRIVATE libmaskbake mb_fixtures embree)
