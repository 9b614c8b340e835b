# The fuzz targets. Each NAME has its source fuzz/fuzz_NAME.c (defining LLVMFuzzerTestOneInput
# with fuzz/fuzz_util.h), optional committed seeds in fuzz/seeds/NAME/ and regression inputs in
# tests/regressions/NAME/. Adding a target is that file and one line here: the fuzz build
# (fuzz/CMakeLists.txt, scripts/fuzz.sh) and the regression tests (tests/regressions.cmake)
# both read this list.
set(MB_FUZZ_TARGETS "")
list(APPEND MB_FUZZ_TARGETS obj)
list(APPEND MB_FUZZ_TARGETS ply)
list(APPEND MB_FUZZ_TARGETS off)
list(APPEND MB_FUZZ_TARGETS stl)
list(APPEND MB_FUZZ_TARGETS gltf)
list(APPEND MB_FUZZ_TARGETS glb)
list(APPEND MB_FUZZ_TARGETS pack_source)
list(APPEND MB_FUZZ_TARGETS raster)
