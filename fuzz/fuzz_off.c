/* fuzz_off.c - mb_mesh_load on OFF (COFF/NOFF/STOFF headers, polygon sizes, colours).
 * Drives the public entry point, so it stays valid whatever reader implements the format. */
#include "fuzz/fuzz_util.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return mb_fuzz_mesh_load(data, size, "off");
}
