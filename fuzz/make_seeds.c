/* make_seeds.c - `mb_fuzz_seeds SRCDIR OUTDIR`: writes seed corpora for the fuzz targets into
 * OUTDIR/<target>/ from the procedural fixtures and from the committed meshes
 * SRCDIR/fixtures/{demo,well}, so no corpus needs to be committed.
 *
 * Each mesh is kept small (at most SEED_TRIANGLES triangles: a prefix of the larger ones), since
 * libFuzzer mutates small inputs far faster and a prefix keeps every attribute the file has.
 * Mesh seeds are written by mb_mesh_save in every format (OBJ, binary PLY, OFF, binary STL,
 * glTF + its buffer after a NUL, GLB); raster seeds encode the fixtures' low-poly UVs in the
 * input format fuzz_raster.c decodes. Exit 0, or 1 with a one-line error. */
#define _POSIX_C_SOURCE 200809L
#include "fixtures.h"
#include "maskbake.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define SEED_TRIANGLES 64

static const char *const mesh_formats[] = {"obj", "ply", "off", "stl", "gltf", "glb"};
#define MESH_FORMAT_COUNT (sizeof mesh_formats / sizeof mesh_formats[0])

static int make_dir(const char *path)
{
    if (mkdir(path, 0755) == 0 || errno == EEXIST)
        return 1;
    fprintf(stderr, "mb_fuzz_seeds: %s: cannot create: %s\n", path, strerror(errno));
    return 0;
}

static unsigned char *read_all(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    unsigned char *data = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len == cap) {
            unsigned char *grown = realloc(data, cap ? 2 * cap : 65536);
            if (!grown)
                break;
            data = grown;
            cap = cap ? 2 * cap : 65536;
        }
        size_t got = fread(data + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    int ok = !ferror(f) && data;
    fclose(f);
    if (!ok) {
        free(data);
        return NULL;
    }
    *size = len;
    return data;
}

/* Writes a to path, then, when b is not NULL, a NUL and b. */
static int write_seed(const char *path, const void *a, size_t a_size, const void *b, size_t b_size)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    int ok = fwrite(a, 1, a_size, f) == a_size;
    if (ok && b) {
        ok = fputc(0, f) != EOF && fwrite(b, 1, b_size, f) == b_size;
    }
    return fclose(f) == 0 && ok;
}

/* The first n triangles of src with only the vertices they use (renumbered in first use). */
static mb_result prefix_mesh(const mb_mesh *src, size_t n, mb_mesh *dst, mb_error *err)
{
    if (n > src->triangle_count)
        n = src->triangle_count;
    uint32_t *map = malloc((src->vertex_count ? src->vertex_count : 1) * sizeof *map);
    if (!map)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    memset(map, 0xff, src->vertex_count * sizeof *map);
    size_t used = 0;
    for (size_t i = 0; i < 3 * n; ++i)
        if (map[src->indices[i]] == UINT32_MAX)
            map[src->indices[i]] = (uint32_t)used++;
    mb_result r = mb_mesh_alloc(dst, used, n, src->normals != NULL, src->colors != NULL, src->uvs != NULL, err);
    if (r != MB_OK) {
        free(map);
        return r;
    }
    for (size_t v = 0; v < src->vertex_count; ++v) {
        uint32_t d = map[v];
        if (d == UINT32_MAX)
            continue;
        memcpy(dst->positions + 3 * (size_t)d, src->positions + 3 * v, 3 * sizeof(double));
        if (src->normals)
            memcpy(dst->normals + 3 * (size_t)d, src->normals + 3 * v, 3 * sizeof(float));
        if (src->colors)
            memcpy(dst->colors + 4 * (size_t)d, src->colors + 4 * v, 4 * sizeof(float));
    }
    for (size_t i = 0; i < 3 * n; ++i)
        dst->indices[i] = map[src->indices[i]];
    if (src->uvs)
        memcpy(dst->uvs, src->uvs, 6 * n * sizeof(float));
    free(map);
    return MB_OK;
}

/* Saves mesh in every format through mb_mesh_save into scratch and copies each file to
 * out/<format>/<label>.<format> (glTF: the JSON, a NUL, the buffer). */
static int write_mesh_seeds(const char *out, const char *scratch, const char *label, const mb_mesh *mesh)
{
    for (size_t f = 0; f < MESH_FORMAT_COUNT; ++f) {
        const char *ext = mesh_formats[f];
        char tmp[4096], bin[4096], seed[4096];
        snprintf(tmp, sizeof tmp, "%s/in.%s", scratch, ext);
        snprintf(bin, sizeof bin, "%s/in.bin", scratch);
        snprintf(seed, sizeof seed, "%s/%s/%s.%s", out, ext, label, ext);
        mb_error err = {{0}};
        if (mb_mesh_save(tmp, mesh, &err) != MB_OK) {
            fprintf(stderr, "mb_fuzz_seeds: %s\n", err.message);
            return 0;
        }
        size_t size = 0, bin_size = 0;
        unsigned char *data = read_all(tmp, &size);
        unsigned char *bin_data = !strcmp(ext, "gltf") ? read_all(bin, &bin_size) : NULL;
        int ok = data && (strcmp(ext, "gltf") || bin_data) &&
                 write_seed(seed, data, size, bin_data, bin_size);
        free(data);
        free(bin_data);
        unlink(tmp);
        unlink(bin);
        if (!ok) {
            fprintf(stderr, "mb_fuzz_seeds: %s: cannot write\n", seed);
            return 0;
        }
    }
    return 1;
}

static void put_u16(unsigned char *p, unsigned v)
{
    p[0] = (unsigned char)(v & 0xff);
    p[1] = (unsigned char)(v >> 8);
}

/* fuzz_raster.c's input for the first SEED_TRIANGLES UV triangles of mesh: header
 * (w, h, tile, flags, tile2) then 16-bit fixed point over [-0.25, 1.25], or raw floats. */
static int write_raster_seed(const char *out, const char *label, const mb_mesh *mesh, int size,
                             int tile_a, int tile_b, int supersample, int raw)
{
    if (!mesh->uvs)
        return 1;
    size_t n = mesh->triangle_count < SEED_TRIANGLES ? mesh->triangle_count : SEED_TRIANGLES;
    size_t bytes = 5 + 6 * n * (raw ? 4 : 2);
    unsigned char *buf = malloc(bytes);
    if (!buf)
        return 0;
    buf[0] = (unsigned char)(size - 1);
    buf[1] = (unsigned char)(size - 1);
    buf[2] = (unsigned char)(tile_a - 1);
    buf[3] = (unsigned char)((supersample - 1) | (raw ? 4 : 0));
    buf[4] = (unsigned char)(tile_b - 1);
    unsigned char *p = buf + 5;
    for (size_t i = 0; i < 6 * n; ++i) {
        float u = mesh->uvs[i];
        if (raw) {
            uint32_t bits;
            memcpy(&bits, &u, sizeof bits);
            for (int k = 0; k < 4; ++k)
                *p++ = (unsigned char)(bits >> (8 * k));
        } else {
            double q = floor((u + 0.25) / 1.5 * 65535.0 + 0.5);
            put_u16(p, q < 0 ? 0u : q > 65535 ? 65535u : (unsigned)q);
            p += 2;
        }
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/raster/%s-%d-k%d%s", out, label, size, supersample, raw ? "-raw" : "");
    int ok = write_seed(path, buf, bytes, NULL, 0);
    free(buf);
    if (!ok)
        fprintf(stderr, "mb_fuzz_seeds: %s: cannot write\n", path);
    return ok;
}

/* Mesh seeds of the prefix of mesh, and raster seeds of its UVs. */
static int seeds_of(const char *out, const char *scratch, const char *label, const mb_mesh *mesh)
{
    mb_mesh small;
    mb_error err = {{0}};
    if (prefix_mesh(mesh, SEED_TRIANGLES, &small, &err) != MB_OK) {
        fprintf(stderr, "mb_fuzz_seeds: %s: %s\n", label, err.message);
        return 0;
    }
    int ok = write_mesh_seeds(out, scratch, label, &small) &&
             write_raster_seed(out, label, &small, 32, 8, 64, 1, 0) &&
             write_raster_seed(out, label, &small, 17, 5, 3, 2, 0) &&
             write_raster_seed(out, label, &small, 48, 48, 7, 1, 1);
    mb_mesh_free(&small);
    return ok;
}

typedef mb_result (*fixture_fn)(mb_mesh *low, mb_mesh *high, mb_error *err);

static mb_result fx_plane(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_plane(2, l, h, e); }
static mb_result fx_well(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_well(1.0, 1.0, 8, l, h, e); }
static mb_result fx_trench(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_trench(1.0, 1.0, 4.0, l, h, e); }
static mb_result fx_wall(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_wall(1.0, 0.1, 2.0, l, h, e); }
static mb_result fx_spheres(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_spheres(48, 0.05, l, h, e); }
static mb_result fx_sculpt(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_sculpt(48, l, h, e); }
static mb_result fx_seam_cube(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_seam_cube(l, h, e); }
static mb_result fx_hard_plane(mb_mesh *l, mb_mesh *h, mb_error *e) { return mb_fixture_hard_plane(l, h, e); }

static const struct {
    const char *name;
    fixture_fn build;
} fixtures[] = {
    {"plane", fx_plane},     {"well", fx_well},         {"trench", fx_trench},
    {"wall", fx_wall},       {"spheres", fx_spheres},   {"sculpt", fx_sculpt},
    {"seam-cube", fx_seam_cube}, {"hard-plane", fx_hard_plane},
};

/* Source texts of `maskbake pack`: constants, paths, every modifier and the documented
 * ambiguities (pack.h). */
static const char *const pack_sources[] = {
    "0", "1", "0.5", "1.0e-1", "0x0.8p0", " 0.25", "1.5", "-0", "nan", "inf",
    "rough.png", "rough.png:invert", "packed.tga:g:invert", "packed.tga:invert:a", "./1",
    "dir/img.exr:r", "C:/maps/ao.png:g", "a:b:c", "x:r:r", "x:invert:invert", ":r", "img:",
    "img.png:R", "img.png:rgb",
    "min(normal-variance, invert(material.roughness))", "remap(ao, 0.25, 0.75)", "smoothstep(curvature, 1, 0)",
    "gamma(ao, 2.2)", "mul(max(ao, 'a b.png':g), invert(0.5))", "normal-varience", "remap(ao, 0.5)", "min(ao, 1",
    "invert(invert(invert(vertex-color.r)))", "mul(\"x,y.exr\":a:invert, low-material.metallic)",
};

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: mb_fuzz_seeds SRCDIR OUTDIR\n");
        return 2;
    }
    const char *src = argv[1], *out = argv[2];
    char path[4096], scratch[4096];
    snprintf(scratch, sizeof scratch, "%s/.scratch", out);
    if (!make_dir(out) || !make_dir(scratch))
        return 1;
    const char *dirs[] = {"obj", "ply", "off", "stl", "gltf", "glb", "raster", "pack_source"};
    for (size_t i = 0; i < sizeof dirs / sizeof dirs[0]; ++i) {
        snprintf(path, sizeof path, "%s/%s", out, dirs[i]);
        if (!make_dir(path))
            return 1;
    }

    int ok = 1;
    for (size_t i = 0; ok && i < sizeof fixtures / sizeof fixtures[0]; ++i) {
        mb_mesh low, high;
        mb_error err = {{0}};
        if (fixtures[i].build(&low, &high, &err) != MB_OK) {
            fprintf(stderr, "mb_fuzz_seeds: fixture %s: %s\n", fixtures[i].name, err.message);
            return 1;
        }
        char label[128];
        snprintf(label, sizeof label, "%s-low", fixtures[i].name);
        ok = seeds_of(out, scratch, label, &low);
        snprintf(label, sizeof label, "%s-high", fixtures[i].name);
        ok = ok && seeds_of(out, scratch, label, &high);
        mb_mesh_free(&low);
        mb_mesh_free(&high);
    }
    static const char *const committed[] = {"demo/low.obj", "demo/high.ply", "well/low.obj", "well/high.ply"};
    for (size_t i = 0; ok && i < sizeof committed / sizeof committed[0]; ++i) {
        mb_mesh mesh;
        mb_error err = {{0}};
        snprintf(path, sizeof path, "%s/fixtures/%s", src, committed[i]);
        if (mb_mesh_load(path, NULL, &mesh, &err) != MB_OK) {
            fprintf(stderr, "mb_fuzz_seeds: %s\n", err.message);
            return 1;
        }
        char label[128];
        snprintf(label, sizeof label, "%s", committed[i]);
        for (char *c = label; *c; ++c)
            if (*c == '/' || *c == '.')
                *c = '-';
        ok = seeds_of(out, scratch, label, &mesh);
        mb_mesh_free(&mesh);
    }
    for (size_t i = 0; ok && i < sizeof pack_sources / sizeof pack_sources[0]; ++i) {
        snprintf(path, sizeof path, "%s/pack_source/%02zu", out, i);
        ok = write_seed(path, pack_sources[i], strlen(pack_sources[i]), NULL, 0);
        if (!ok)
            fprintf(stderr, "mb_fuzz_seeds: %s: cannot write\n", path);
    }
    rmdir(scratch);
    return ok ? 0 : 1;
}
