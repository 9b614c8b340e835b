/* fuzz_stl.c - mb_mesh_load on STL, ASCII and binary (facet counts).
 * Drives the public entry point, so it stays valid whatever reader implements the format. */
#include "fuzz/fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return mb_fuzz_mesh_load(data, size, "stl");
}
