/* demo_files.h - the demo sculpt (fixtures/demo) read from its files, for the benchmarks that
 * bake it (bench_passes, bench_footprint). */
#ifndef MB_BENCH_DEMO_FILES_H
#define MB_BENCH_DEMO_FILES_H

#include "maskbake.h"

/* Loads DIR/low.obj (UVs required) into *low and DIR/high.ply into *high. Returns MB_OK, or the
 * loader's error in *err (both meshes then freed). */
mb_result bench_load_demo(const char *dir, mb_mesh *low, mb_mesh *high, mb_error *err);

#endif
