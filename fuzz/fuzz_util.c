/* fuzz_util.c - scaffolding shared by the fuzz targets (contract: fuzz_util.h). */
#define _POSIX_C_SOURCE 200809L
#include "fuzz/fuzz_util.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void mb_fuzz_fail(const char *file, int line, const char *what)
{
    fprintf(stderr, "%s:%d: fuzz contract violated: %s\n", file, line, what);
    abort();
}

static char fuzz_dir[512];
static char fuzz_path[600];

static void remove_fuzz_dir(void)
{
    if (!fuzz_dir[0])
        return;
    /* Only files this process wrote live here, by the names mb_fuzz_write was given; the
     * directory holds no subdirectories, so unlinking every entry is enough. */
    static const char *const names[] = {"in.obj", "in.ply", "in.off", "in.stl", "in.gltf",
                                        "in.glb", "in.bin"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i) {
        snprintf(fuzz_path, sizeof fuzz_path, "%s/%s", fuzz_dir, names[i]);
        unlink(fuzz_path);
    }
    rmdir(fuzz_dir);
}

static int usable_dir(const char *d)
{
    struct stat st;
    return d && *d && stat(d, &st) == 0 && S_ISDIR(st.st_mode) && access(d, W_OK | X_OK) == 0;
}

const char *mb_fuzz_dir(void)
{
    if (fuzz_dir[0])
        return fuzz_dir;
    const char *candidates[] = {getenv("MB_FUZZ_TMP"), "/dev/shm", getenv("TMPDIR"), "/tmp"};
    const char *base = NULL;
    for (size_t i = 0; i < sizeof candidates / sizeof candidates[0] && !base; ++i)
        if (usable_dir(candidates[i]))
            base = candidates[i];
    if (!base)
        mb_fuzz_fail(__FILE__, __LINE__, "no writable temporary directory");
    int n = snprintf(fuzz_dir, sizeof fuzz_dir, "%s/maskbake-fuzz-XXXXXX", base);
    if (n < 0 || (size_t)n >= sizeof fuzz_dir || !mkdtemp(fuzz_dir)) {
        fuzz_dir[0] = 0;
        mb_fuzz_fail(__FILE__, __LINE__, "cannot create the temporary directory");
    }
    atexit(remove_fuzz_dir);
    return fuzz_dir;
}

const char *mb_fuzz_write(const char *name, const void *data, size_t size)
{
    snprintf(fuzz_path, sizeof fuzz_path, "%s/%s", mb_fuzz_dir(), name);
    int fd = open(fuzz_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0)
        mb_fuzz_fail(__FILE__, __LINE__, "cannot create an input file");
    const unsigned char *p = data;
    while (size > 0) {
        ssize_t w = write(fd, p, size);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            mb_fuzz_fail(__FILE__, __LINE__, "cannot write an input file");
        p += w;
        size -= (size_t)w;
    }
    if (close(fd) != 0)
        mb_fuzz_fail(__FILE__, __LINE__, "cannot close an input file");
    return fuzz_path;
}

void mb_fuzz_check_error(const mb_error *err, const char *path)
{
    size_t len = strnlen(err->message, sizeof err->message);
    MB_FUZZ_REQUIRE(len > 0, "an error without a message");
    MB_FUZZ_REQUIRE(len < sizeof err->message, "an error message without its terminator");
    MB_FUZZ_REQUIRE(!strchr(err->message, '\n'), "an error message of more than one line");
    if (path)
        MB_FUZZ_REQUIRE(strstr(err->message, path) != NULL, "an error message that does not name the file");
}

/* Inputs up to this size never legitimately exhaust memory (libFuzzer's are at most 16 KiB). */
#define MB_FUZZ_NOMEM_MIN_BYTES (1u << 20)

static int mesh_is_zeroed(const mb_mesh *m)
{
    static const mb_mesh zero;  /* every member is a size_t or a pointer: no padding */
    return !memcmp(m, &zero, sizeof zero);
}

static void check_loaded_mesh(const mb_mesh *m, const char *path)
{
    mb_error err = {{0}};
    MB_FUZZ_REQUIRE(mb_mesh_validate(m, path, m->uvs != NULL, &err) == MB_OK,
                    "mb_mesh_load returned a mesh that mb_mesh_validate rejects");
    MB_FUZZ_REQUIRE(mb_mesh_validate(m, path, 1, &err) == (m->uvs ? MB_OK : MB_ERR_INPUT),
                    "mb_mesh_validate's require_uvs disagrees with the mesh");
    if (m->normals)
        for (size_t i = 0; i < m->vertex_count; ++i) {
            const float *n = m->normals + 3 * i;
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            MB_FUZZ_REQUIRE(fabs(len - 1.0) < 1e-3, "a loaded normal is not unit length");
        }
    if (m->colors)
        for (size_t i = 0; i < 4 * m->vertex_count; ++i)
            MB_FUZZ_REQUIRE(m->colors[i] >= 0.0f && m->colors[i] <= 1.0f, "a loaded colour is outside [0, 1]");
    MB_FUZZ_REQUIRE((m->material_count == 0) == (m->materials == NULL),
                    "material_count and materials disagree");
}

int mb_fuzz_mesh_load(const uint8_t *data, size_t size, const char *ext)
{
    char name[16];
    snprintf(name, sizeof name, "in.%s", ext);
    size_t main_size = size;
    int split = !strcmp(ext, "gltf");
    if (split) {
        const uint8_t *nul = memchr(data, 0, size);
        if (nul) {
            main_size = (size_t)(nul - data);
            mb_fuzz_write("in.bin", nul + 1, size - main_size - 1);
        } else {
            /* A .bin left by an earlier input would make this one's result depend on history. */
            snprintf(fuzz_path, sizeof fuzz_path, "%s/in.bin", mb_fuzz_dir());
            unlink(fuzz_path);
        }
    }
    char path[sizeof fuzz_path];
    snprintf(path, sizeof path, "%s", mb_fuzz_write(name, data, main_size));

    mb_mesh mesh;
    memset(&mesh, 0x5a, sizeof mesh);  /* the loader must zero it, whatever it held */
    mb_error err = {{0}};
    mb_result r = mb_mesh_load(path, NULL, &mesh, &err);
    static int verbose = -1;
    if (verbose < 0)
        verbose = getenv("MB_FUZZ_VERBOSE") != NULL;
    if (verbose && r == MB_OK)
        fprintf(stderr, "  loaded: %zu triangles, %zu vertices%s%s%s\n", mesh.triangle_count, mesh.vertex_count,
                mesh.uvs ? ", uvs" : "", mesh.normals ? ", normals" : "", mesh.colors ? ", colors" : "");
    else if (verbose)
        fprintf(stderr, "  error: %s\n", err.message);
    if (r == MB_OK) {
        check_loaded_mesh(&mesh, path);
    } else {
        /* Out of memory is no answer for a file of a few kilobytes on this machine: a count
         * the file cannot back must be refused as input before anything is allocated. */
        MB_FUZZ_REQUIRE(r != MB_ERR_NOMEM || size > MB_FUZZ_NOMEM_MIN_BYTES,
                        "mb_mesh_load ran out of memory on a small input");
        MB_FUZZ_REQUIRE(r == MB_ERR_INPUT || r == MB_ERR_NOMEM,
                        "mb_mesh_load failed with a code other than input or out-of-memory");
        mb_fuzz_check_error(&err, path);
        MB_FUZZ_REQUIRE(mesh_is_zeroed(&mesh), "mb_mesh_load failed but left the mesh non-zero");
    }
    /* The flat-shading path of the OBJ reader (a high poly's load): the same answer, and a mesh
     * as sound, with either vertex normals or face normals, never both. */
    if (!strcmp(ext, "obj")) {
        mb_mesh flat;
        memset(&flat, 0x5a, sizeof flat);
        mb_error ferr = {{0}};
        const mb_load_options lo = {.flat_shading = 1};
        mb_result rf = mb_mesh_load(path, &lo, &flat, &ferr);
        MB_FUZZ_REQUIRE(rf == r, "flat_shading changed mb_mesh_load's result");
        if (rf == MB_OK) {
            check_loaded_mesh(&flat, path);
            MB_FUZZ_REQUIRE(flat.triangle_count == mesh.triangle_count, "flat_shading changed the triangle count");
            MB_FUZZ_REQUIRE(!(flat.face_normals && flat.normals), "both vertex and face normals");
        } else {
            MB_FUZZ_REQUIRE(mesh_is_zeroed(&flat), "mb_mesh_load failed but left the mesh non-zero");
        }
        mb_mesh_free(&flat);
    }
    mb_mesh_free(&mesh);
    return 0;
}
