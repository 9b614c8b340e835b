/* bake_job.c - a whole bake into a folder in one call of libmaskbake's job API (maskbake/job.h):
 * the HDRP mask map, the glTF ORM map and the normal map, model.gltf pointing at them and
 * report.json, staged and committed as one output set; the guard refuses to replace a file
 * maskbake did not write. The same run `maskbake bake --outputs mask,orm,normal,gltf` does.
 * Build: cc bake_job.c $(pkg-config --cflags --libs maskbake)
 * Run:   ./bake_job low.obj high.ply OUT_DIR [size] */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include <maskbake/job.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void say(void *user, mb_job_message kind, const char *text)
{
    fprintf(stderr, "%s: %s: %s\n", (const char *)user, kind == MB_JOB_NOTE ? "note" : "warning", text);
}

int main(int argc, char **argv)
{
    if (argc < 4)
        return fprintf(stderr, "usage: %s LOW HIGH OUT_DIR [SIZE]\n", argv[0]), 2;
    const char *maps[3] = {"mask", "orm", "normal"};
    mb_output outputs[3] = {{0}};
    mb_error err = {{0}};
    mb_result r = MB_OK;
    for (int i = 0; i < 3 && r == MB_OK; ++i) { /* each built-in map under its own file name */
        const char *file = NULL;
        mb_custom_layout layout;
        if ((r = mb_output_builtin_init(maps[i], &outputs[i], &err)) == MB_OK && mb_output_builtin(maps[i], &layout, &file))
            outputs[i].name = strdup(file);
    }
    mb_job_options job = {.low.path = argv[1], .high.path = argv[2], .out.path = argv[3], .outputs = outputs,
                          .output_count = 3, .gltf = 1, .log = say, .user = argv[0]};
    job.bake.width = job.bake.height = argc > 4 ? atoi(argv[4]) : 256;
    job.bake.samples = 64;
    mb_job_result done = {0};
    if (r == MB_OK)
        r = mb_job_run(&job, &done, &err);
    if (r == MB_OK)
        printf("%s: %llu texels covered, %zu files in %s\n", argv[0], (unsigned long long)done.stats.covered_texels,
               done.file_count, argv[3]);
    else
        fprintf(stderr, "%s: %s\n", argv[0], err.message);
    mb_job_result_free(&done);
    for (int i = 0; i < 3; ++i)
        mb_output_free(&outputs[i]);
    return mb_result_exit_code(r);
}
