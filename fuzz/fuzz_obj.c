/* fuzz_obj.c - mb_mesh_load on OBJ (v, vt, vn, f with negative and slash indices, o/g/usemtl lines).
 * Drives the public entry point, so it stays valid whatever reader implements the format. */
#include "fuzz/fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return mb_fuzz_mesh_load(data, size, "obj");
}
