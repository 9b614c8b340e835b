/* bake.c - bake AO of a high poly onto a low poly's UVs and write an HDRP mask map, through
 * libmaskbake's public API. Build: cc bake.c $(pkg-config --cflags --libs maskbake)
 * Run:   ./bake low.obj high.ply mask.png [size] */
#include <maskbake.h>

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc < 4)
        return fprintf(stderr, "usage: %s LOW HIGH MASK.png [SIZE]\n", argv[0]), 2;
    mb_error err = {{0}};
    mb_mesh low = {0}, high = {0};
    mb_load_options low_opts = {.require_uvs = 1}, high_opts = {.skip_uvs = 1};
    mb_bake_options opts = {.width = argc > 4 ? atoi(argv[4]) : 256, .samples = 64};
    opts.height = opts.width;
    mb_bake_result baked = {0};
    mb_result r = mb_mesh_load(argv[1], &low_opts, &low, &err);
    if (r == MB_OK)
        r = mb_mesh_load(argv[2], &high_opts, &high, &err);
    if (r == MB_OK)
        r = mb_bake(&low, &high, &opts, &baked, &err); /* AO only: the default signal set */
    if (r == MB_OK) {
        mb_channel_set set;
        mb_channel_set_init(&set, baked.width, baked.height); /* neutral values elsewhere */
        set.planes[MB_CH_AO] = baked.signals[MB_SIG_AO];
        r = mb_layout_write(argv[3], mb_layout_find("hdrp-mask"), &set, NULL, &err);
    }
    if (r != MB_OK)
        fprintf(stderr, "bake: %s\n", err.message);
    mb_bake_result_free(&baked);
    mb_mesh_free(&high);
    mb_mesh_free(&low);
    return mb_result_exit_code(r);
}
