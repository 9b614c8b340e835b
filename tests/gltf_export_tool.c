/* gltf_export_tool.c - `mb_test_gltf_export IN_MESH OUT.gltf|OUT.glb [--glb] [--images]`:
 * loads any mesh mb_mesh_load reads (UVs required) and exports it with mb_gltf_export, so the
 * validator test can check real exports. --images also writes tiny real orm.png and mask.png
 * (4 x 4, through mb_image_write) next to OUT, because the validator reads the images the
 * glTF names. Exit codes: 0 ok, otherwise the mb_result's exit code. */
#include "maskbake.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Writes a 4 x 4 image of `channels` channels, each texel `value`, as dir/name. */
static mb_result write_png(const char *out, const char *name, int channels, float value, mb_error *err)
{
    char path[4096];
    const char *slash = strrchr(out, '/');
    int dir_len = slash ? (int)(slash - out + 1) : 0;
    if (snprintf(path, sizeof path, "%.*s%s", dir_len, out, name) >= (int)sizeof path)
        return mb_error_set(err, MB_ERR_USAGE, "%s: path too long", out);
    float pixels[4 * 4 * 4];
    for (int i = 0; i < 4 * 4 * channels; ++i)
        pixels[i] = value;
    mb_image img = {4, 4, channels, pixels};
    return mb_image_write(path, &img, NULL, err);
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    int binary = 0, images = 0;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--glb"))
            binary = 1;
        else if (!strcmp(argv[i], "--images"))
            images = 1;
        else if (!in)
            in = argv[i];
        else if (!out)
            out = argv[i];
        else
            in = NULL, i = argc;
    }
    if (!in || !out) {
        fprintf(stderr, "usage: mb_test_gltf_export IN_MESH OUT.gltf|OUT.glb [--glb] [--images]\n");
        return 2;
    }
    mb_error err = {{0}};
    mb_mesh mesh;
    mb_load_options lo = {.require_uvs = 1};
    mb_result r = mb_mesh_load(in, &lo, &mesh, &err);
    if (r == MB_OK) {
        mb_gltf_export_options o;
        memset(&o, 0, sizeof o);
        o.binary = binary;
        r = mb_gltf_export(out, &mesh, &o, &err);
        mb_mesh_free(&mesh);
    }
    if (r == MB_OK && images)
        r = write_png(out, "orm.png", 3, 0.5f, &err);
    if (r == MB_OK && images)
        r = write_png(out, "mask.png", 4, 0.5f, &err);
    if (r != MB_OK) {
        fprintf(stderr, "mb_test_gltf_export: %s\n", err.message);
        return mb_result_exit_code(r);
    }
    return 0;
}
