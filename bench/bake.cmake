# bench_ao: AO throughput of mb_bake against Embree's query paths (single rays, packets, streams)
# on the same scene and rays, plus peak memory per high-poly triangle and texel. Not a test.
add_library(mb_bench_ao_paths STATIC ${CMAKE_CURRENT_SOURCE_DIR}/ao_paths.c)
target_include_directories(mb_bench_ao_paths PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mb_bench_ao_paths PUBLIC libmaskbake embree)
add_executable(bench_ao ${CMAKE_CURRENT_SOURCE_DIR}/bench_ao.c)
target_link_libraries(bench_ao PRIVATE mb_bench_ao_paths mb_fixtures)
# bench_bvh: build seconds, BVH bytes and build + trace seconds for every Embree build quality,
# robust on and off, and compact leaves. Not a test.
add_executable(bench_bvh ${CMAKE_CURRENT_SOURCE_DIR}/bench_bvh.c)
target_link_libraries(bench_bvh PRIVATE mb_bench_ao_paths mb_fixtures)
# bench_project: the projection ray by ray (rtcIntersect1) against the bake's row streams
# (rtcIntersect1M), for every back-face rule and a cage; exits 1 unless the hits are identical.
add_executable(bench_project ${CMAKE_CURRENT_SOURCE_DIR}/bench_project.c)
target_link_libraries(bench_project PRIVATE mb_bench_ao_paths mb_fixtures)
