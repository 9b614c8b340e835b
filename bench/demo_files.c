/* demo_files.c - the demo sculpt from its files (contract: demo_files.h). */
#include "demo_files.h"

#include <stdio.h>

mb_result bench_load_demo(const char *dir, mb_mesh *low, mb_mesh *high, mb_error *err)
{
    char low_path[4096], high_path[4096];
    snprintf(low_path, sizeof low_path, "%s/low.obj", dir);
    snprintf(high_path, sizeof high_path, "%s/high.ply", dir);
    mb_load_options lo = {.require_uvs = 1};
    mb_result r = mb_mesh_load(low_path, &lo, low, err);
    if (r == MB_OK && (r = mb_mesh_load(high_path, NULL, high, err)) != MB_OK)
        mb_mesh_free(low);
    return r;
}
