# glTF write/read throughput: not a test, run by hand or scripts/bench.sh.
add_executable(bench_gltf ${CMAKE_CURRENT_SOURCE_DIR}/bench_gltf.c)
target_include_directories(bench_gltf PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_gltf PRIVATE libmaskbake mb_fixtures)
