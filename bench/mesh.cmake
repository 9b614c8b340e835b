# The sculpt fixture written as a sculpting tool exports it: shared by the file benchmarks.
add_library(mb_bench_sculpt_files STATIC ${CMAKE_CURRENT_SOURCE_DIR}/sculpt_files.c)
target_include_directories(mb_bench_sculpt_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mb_bench_sculpt_files PUBLIC libmaskbake mb_fixtures)
# Mesh loading benchmark: not a test, run by hand or scripts/bench.sh.
add_executable(bench_mesh_load ${CMAKE_CURRENT_SOURCE_DIR}/bench_mesh_load.c)
target_include_directories(bench_mesh_load PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_mesh_load PRIVATE mb_bench_sculpt_files)
# Low polys and variants of real sample models for bench/real_assets.sh (meshoptimizer's simplifier).
add_executable(decimate ${CMAKE_CURRENT_SOURCE_DIR}/decimate.c)
target_link_libraries(decimate PRIVATE libmaskbake meshoptimizer::meshoptimizer m)
# The figures of bench/real_assets.sh from a bake's ao, coverage and miss EXRs.
add_executable(ao_stats ${CMAKE_CURRENT_SOURCE_DIR}/ao_stats.c)
target_link_libraries(ao_stats PRIVATE libmaskbake m)

add_executable(texture_stats ${CMAKE_CURRENT_SOURCE_DIR}/texture_stats.c)
target_link_libraries(texture_stats PRIVATE libmaskbake m)
