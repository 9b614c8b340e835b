# bench_e2e: peak RSS and stage seconds of a whole `maskbake bake` of a sculpt-sized OBJ, run as a
# separate process. Not a test.
add_executable(bench_e2e ${CMAKE_CURRENT_SOURCE_DIR}/bench_e2e.c)
target_link_libraries(bench_e2e PRIVATE mb_bench_sculpt_files PkgConfig::JANSSON)
target_compile_definitions(bench_e2e PRIVATE MB_MASKBAKE="$<TARGET_FILE:maskbake>")
add_dependencies(bench_e2e maskbake)
