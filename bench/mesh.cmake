# Mesh loading benchmark: not a test, run by hand or scripts/bench.sh.
add_executable(bench_mesh_load ${CMAKE_CURRENT_SOURCE_DIR}/bench_mesh_load.c)
target_include_directories(bench_mesh_load PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_mesh_load PRIVATE libmaskbake mb_fixtures)
