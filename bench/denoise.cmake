# bench_denoise: AO error, raw and denoised, against exact and converged references versus rays
# and seconds (the accuracy curve's denoised side). Prints Markdown; not a test.
add_executable(bench_denoise ${CMAKE_CURRENT_SOURCE_DIR}/bench_denoise.c)
target_include_directories(bench_denoise PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_denoise PRIVATE libmaskbake mb_fixtures)
