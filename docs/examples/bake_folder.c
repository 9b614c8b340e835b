/* bake_folder.c - bake AO into an output folder as a plugin would, through libmaskbake's public
 * headers alone: the output guard refuses to write over the inputs or over files maskbake did
 * not write, the HDRP mask map and report.json are staged in an output set, and the set is
 * committed as one (the folder then holds both, and its record .maskbake.owned lists them).
 * Build: cc bake_folder.c $(pkg-config --cflags --libs maskbake)
 * Run:   ./bake_folder low.obj high.ply OUT_DIR [size] */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include <maskbake.h>
#include <maskbake/output.h>
#include <maskbake/outputs.h>
#include <maskbake/report.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc < 4)
        return fprintf(stderr, "usage: %s LOW HIGH OUT_DIR [SIZE]\n", argv[0]), 2;
    const char *inputs[] = {argv[1], argv[2]};
    char finals[2][4096];
    snprintf(finals[0], sizeof finals[0], "%s/mask.png", argv[3]);
    snprintf(finals[1], sizeof finals[1], "%s/report.json", argv[3]);
    const char *outputs[] = {finals[0], finals[1]};

    mb_error err = {{0}};
    mb_mesh low = {0}, high = {0};
    mb_load_options low_opts = {.require_uvs = 1}, high_opts = {.skip_uvs = 1};
    mb_channel_sources channels = {0};
    mb_output mask = {0};
    mb_bake_result baked = {0};
    mb_output_set *set = NULL;
    mb_bake_options opts = {.width = argc > 4 ? atoi(argv[4]) : 256, .samples = 64};
    opts.height = opts.width;

    /* Nothing is read or baked before the guard has said the outputs may be written. */
    mb_result r = mb_output_guard_check(inputs, 2, outputs, 2, 0, NULL, &err);
    if (r == MB_OK)
        r = mb_channel_sources_init(&channels, &err); /* AO baked, the rest the defaults */
    if (r == MB_OK)
        r = mb_output_builtin_init("mask", &mask, &err);
    if (r == MB_OK)
        r = mb_mesh_load(argv[1], &low_opts, &low, &err);
    if (r == MB_OK)
        r = mb_mesh_load(argv[2], &high_opts, &high, &err);
    if (r == MB_OK) {
        opts.signals = mb_outputs_signals(&mask, 1, &channels); /* exactly what the map reads */
        opts.signals_given = 1;
        r = mb_bake(&low, &high, &opts, &baked, &err);
    }
    const char *staged_mask = NULL, *staged_report = NULL;
    if (r == MB_OK)
        r = mb_output_set_begin(argv[3], NULL, &set, &err);
    if (r == MB_OK)
        r = mb_output_set_add(set, "mask.png", 0, &staged_mask, &err);
    if (r == MB_OK)
        r = mb_output_set_add(set, "report.json", 0, &staged_report, &err);
    if (r == MB_OK) {
        mask.path = strdup(staged_mask);
        mask.name = strdup("mask.png");
        mb_source_inputs in = {.width = baked.width, .height = baked.height};
        for (int s = 0; s < MB_SIG_COUNT; ++s)
            in.signals[s] = baked.signals[s];
        r = mask.path && mask.name ? mb_outputs_write(&mask, 1, &channels, &in, &err)
                                   : mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
    }
    if (r == MB_OK) {
        mb_report report = {.stats = &baked.stats, .options = &opts, .result = &baked, .channels = &channels,
                            .images = &mask, .image_count = 1, .base_smoothness = -1, .max_miss = 0.5,
                            .low = argv[1], .high = argv[2], .outputs = outputs, .output_count = 2};
        r = mb_report_write(staged_report, &report, &err);
    }
    if (r == MB_OK)
        r = mb_output_set_commit(set, &err); /* both files appear at once, or neither */
    if (r != MB_OK)
        fprintf(stderr, "bake_folder: %s\n", err.message);
    mb_output_set_release(set);
    mb_output_free(&mask);
    mb_channel_sources_free(&channels);
    mb_bake_result_free(&baked);
    mb_mesh_free(&high);
    mb_mesh_free(&low);
    return mb_result_exit_code(r);
}
