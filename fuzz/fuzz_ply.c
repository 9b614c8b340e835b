/* fuzz_ply.c - mb_mesh_load on PLY, ASCII and binary (header counts, property lists, colours, UVs).
 * Drives the public entry point, so it stays valid whatever reader implements the format. */
#include "fuzz/fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return mb_fuzz_mesh_load(data, size, "ply");
}
