# bench_ao: AO throughput of mb_bake against a raw Embree rtcOccluded1 loop on the same scene,
# plus peak memory per high-poly triangle and texel. Not a test.
add_executable(bench_ao ${CMAKE_CURRENT_SOURCE_DIR}/bench_ao.c)
target_include_directories(bench_ao PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bench_ao PRIVATE libmaskbake mb_fixtures embree)
