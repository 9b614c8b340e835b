/* load.c - mesh files in: checks the path, dispatches by extension to maskbake's own readers
 * (OBJ, PLY, OFF, STL) or the tinygltf shim, and validates what came back, so every caller gets
 * the same guarantees whatever the format. Writing is pack/mesh_save.c. */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"
#include "mesh/gltf_tinygltf.h"
#include "mesh/mesh_format.h"
#include "mesh/reader.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

mb_mesh_format mb_mesh_format_from_path(const char *path)
{
    static const struct {
        const char *ext;
        mb_mesh_format format;
    } table[] = {
        {"obj", MB_MESH_FORMAT_OBJ}, {"ply", MB_MESH_FORMAT_PLY},   {"off", MB_MESH_FORMAT_OFF},
        {"stl", MB_MESH_FORMAT_STL}, {"gltf", MB_MESH_FORMAT_GLTF}, {"glb", MB_MESH_FORMAT_GLB},
    };
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    if (!dot || (slash && dot < slash))
        return MB_MESH_FORMAT_UNKNOWN;
    for (size_t i = 0; i < sizeof table / sizeof table[0]; ++i)
        if (!strcasecmp(dot + 1, table[i].ext))
            return table[i].format;
    return MB_MESH_FORMAT_UNKNOWN;
}

const char *mb_file_status_problem(const struct stat *st)
{
    if (S_ISDIR(st->st_mode))
        return NULL; /* a part folder */
    if (S_ISFIFO(st->st_mode))
        return "is a FIFO (named pipe)";
    if (S_ISSOCK(st->st_mode))
        return "is a socket";
    if (S_ISCHR(st->st_mode) || S_ISBLK(st->st_mode))
        return "is a device";
    if (!S_ISREG(st->st_mode))
        return "is not a regular file";
    if (st->st_size == 0)
        return "is empty (0 bytes)";
    return NULL;
}

void mb_load_warn(const mb_load_options *opts, const char *fmt, ...)
{
    if (!opts || !opts->warning)
        return;
    char message[sizeof ((mb_error *)0)->message];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    opts->warning(opts->warning_user, message);
}

/* Loader normals may be missing for some vertices (an OBJ whose faces do not all name a "vn",
 * PLY zeros): the contract says unit length, so replace those by smooth normals. */
static mb_result repair_normals(mb_mesh *mesh, const char *path, mb_error *err)
{
    size_t bad = 0;
    for (size_t i = 0; i < mesh->vertex_count; ++i) {
        float *n = mesh->normals + 3 * i;
        double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        if (!isfinite(len) || len < 1e-20) {
            ++bad;
            continue;
        }
        for (int c = 0; c < 3; ++c)
            n[c] = (float)(n[c] / len);
    }
    if (!bad)
        return MB_OK;
    float *smooth = malloc(3 * mesh->vertex_count * sizeof(float));
    if (!smooth)
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory computing normals", path);
    mb_result r = mb_mesh_vertex_normals(mesh, smooth, err);
    if (r == MB_OK)
        for (size_t i = 0; i < mesh->vertex_count; ++i) {
            float *n = mesh->normals + 3 * i;
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            if (!isfinite(len) || len < 0.5)
                memcpy(n, smooth + 3 * i, 3 * sizeof(float));
        }
    free(smooth);
    return r;
}

/* The UV set 0 of a format without texture transforms (OBJ) as texcoords[0], when a material's
 * texture samples it: moved when the caller drops mesh->uvs, else copied. A textured mesh
 * without UVs is MB_ERR_INPUT naming the material. */
static mb_result keep_texture_uvs(mb_mesh *m, const char *path, int move, mb_error *err)
{
    const mb_material *textured = NULL;
    for (size_t i = 0; i < m->material_count && !textured; ++i)
        if (m->materials[i].base_color_texture.file || m->materials[i].roughness_texture.file ||
            m->materials[i].metallic_texture.file || m->materials[i].normal_texture.file)
            textured = &m->materials[i];
    if (!textured)
        return MB_OK;
    if (!m->uvs)
        return mb_error_set(err, MB_ERR_INPUT, "%s: material '%s' has a texture map, but the mesh has no texture "
                            "coordinates", path, textured->name);
    if (move) {
        m->texcoords[0] = m->uvs;
        m->uvs = NULL;
        return MB_OK;
    }
    if (!(m->texcoords[0] = malloc(6 * m->triangle_count * sizeof(float))))
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for texture UVs", path);
    memcpy(m->texcoords[0], m->uvs, 6 * m->triangle_count * sizeof(float));
    return MB_OK;
}

mb_result mb_mesh_load(const char *path, const mb_load_options *opts, mb_mesh *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    if (!path || !*path)
        return mb_error_set(err, MB_ERR_INPUT, "(empty path): no mesh file given");
    struct stat st;
    if (stat(path, &st) != 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    const char *problem = mb_file_status_problem(&st);
    if (problem)
        return mb_error_set(err, MB_ERR_INPUT, "%s: %s, not a mesh file", path, problem);
    if (access(path, R_OK) != 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
    if (S_ISDIR(st.st_mode)) {
        mb_result r = mb_mesh_load_folder(path, opts, out, err);
        if (r == MB_OK)
            r = mb_mesh_validate(out, path, opts ? opts->require_uvs : 0, err);
        if (r != MB_OK)
            mb_mesh_free(out);
        return r;
    }
    mb_mesh_format format = mb_mesh_format_from_path(path);
    const int uv_set = opts ? opts->uv_set : 0;
    if (uv_set < 0)
        return mb_error_set(err, MB_ERR_USAGE, "%s: UV set %d does not exist (sets count from 0)", path, uv_set);
    if (uv_set > 0 && format != MB_MESH_FORMAT_GLTF && format != MB_MESH_FORMAT_GLB &&
        format != MB_MESH_FORMAT_UNKNOWN)
        return mb_error_set(err, MB_ERR_INPUT, "%s: has no UV set %d (this format holds at most UV set 0)",
                            path, uv_set);
    const int skip_uvs = opts && opts->skip_uvs && !opts->require_uvs;
    const int texture_uvs = opts && opts->texture_uvs;
    mb_result r;
    switch (format) {
    case MB_MESH_FORMAT_OBJ:
        r = mb_obj_load(path, opts, opts ? opts->threads : 0, opts ? opts->flat_shading : 0, skip_uvs && !texture_uvs, out,
                        err);
        break;
    case MB_MESH_FORMAT_PLY:
        r = mb_ply_load(path, opts, out, err);
        break;
    case MB_MESH_FORMAT_OFF:
        r = mb_off_load(path, opts, out, err);
        break;
    case MB_MESH_FORMAT_STL:
        r = mb_stl_load(path, opts, out, err);
        break;
    case MB_MESH_FORMAT_GLTF:
    case MB_MESH_FORMAT_GLB:
        r = mb_gltf_load_mesh_info(path, opts, out, NULL, err);
        break;
    default:
        return mb_error_set(err, MB_ERR_INPUT,
                            "%s: unknown mesh format (expected .obj, .ply, .off, .stl, .gltf or .glb)", path);
    }
    if (r == MB_OK && texture_uvs && format != MB_MESH_FORMAT_GLTF && format != MB_MESH_FORMAT_GLB)
        r = keep_texture_uvs(out, path, skip_uvs, err);
    if (r == MB_OK && skip_uvs) {
        free(out->uvs);
        out->uvs = NULL;
    }
    if (r == MB_OK)
        r = mb_mesh_validate(out, path, opts ? opts->require_uvs : 0, err);
    if (r == MB_OK && out->normals)
        r = repair_normals(out, path, err);
    if (r != MB_OK)
        mb_mesh_free(out);
    return r;
}
