/* load_folder.c - a folder of mesh files as one mesh of parts (bake groups from one file a
 * part): the folder's mesh files in byte order of their names, each loaded by mb_mesh_load and
 * appended, the parts of each named as mesh_format.h says. */
#define _POSIX_C_SOURCE 200809L
#include "mesh/mesh_format.h"

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* qsort's order of two paths: byte order, the same on every machine and locale. */
static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

void mb_mesh_folder_files_free(char **paths, size_t count)
{
    for (size_t i = 0; i < count; ++i)
        free(paths[i]);
    free(paths);
}

mb_result mb_mesh_folder_files(const char *dir, char ***paths, size_t *count, mb_error *err)
{
    *paths = NULL;
    *count = 0;
    DIR *d = opendir(dir);
    if (!d)
        return mb_error_set(err, MB_ERR_INPUT, "%s: cannot open the folder: %s", dir, strerror(errno));
    mb_result r = MB_OK;
    size_t capacity = 0;
    char path[PATH_MAX];
    const size_t dl = strlen(dir);
    const char *sep = dl && dir[dl - 1] == '/' ? "" : "/";
    for (struct dirent *e; r == MB_OK && (e = readdir(d));) {
        if (e->d_name[0] == '.') /* ".", "..", and hidden files (.DS_Store, editors' swap files) */
            continue;
        if (snprintf(path, sizeof path, "%s%s%s", dir, sep, e->d_name) >= (int)sizeof path) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s/%s: the path is too long", dir, e->d_name);
            break;
        }
        struct stat st;
        if (lstat(path, &st) != 0) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
            break;
        }
        if (S_ISLNK(st.st_mode)) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: is a symbolic link in the part folder %s; maskbake does not "
                             "follow links it did not make (put the file itself in the folder)", path, dir);
            break;
        }
        if (S_ISDIR(st.st_mode)) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: is a folder inside the part folder %s, which holds one mesh "
                             "file a part (folders inside it are not read)", path, dir);
            break;
        }
        const char *problem = mb_file_status_problem(&st);
        if (problem) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: %s, not a mesh file (in the part folder %s)", path, problem, dir);
            break;
        }
        if (mb_mesh_format_from_path(path) == MB_MESH_FORMAT_UNKNOWN) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: is not a mesh file (a part folder holds only .obj, .ply, .off, "
                             ".stl, .gltf or .glb files)", path);
            break;
        }
        if (*count == capacity) {
            capacity = capacity ? 2 * capacity : 16;
            char **grown = realloc(*paths, capacity * sizeof *grown);
            if (!grown) {
                r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory listing the folder", dir);
                break;
            }
            *paths = grown;
        }
        if (!((*paths)[*count] = strdup(path))) {
            r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory listing the folder", dir);
            break;
        }
        ++*count;
    }
    closedir(d);
    if (r == MB_OK && !*count)
        r = mb_error_set(err, MB_ERR_INPUT, "%s: is a directory with no mesh files in it (a part folder holds one "
                         "mesh file a part)", dir);
    if (r != MB_OK) {
        mb_mesh_folder_files_free(*paths, *count);
        *paths = NULL;
        *count = 0;
        return r;
    }
    qsort(*paths, *count, sizeof **paths, by_name);
    return MB_OK;
}

/* The name without its folder and last extension ("dir/bolt_low.obj" -> "bolt_low"). */
static void file_stem(const char *path, char out[sizeof ((mb_part *)0)->name])
{
    const char *slash = strrchr(path, '/');
    const char *name = slash ? slash + 1 : path;
    const char *dot = strrchr(name, '.');
    const size_t n = dot && dot != name ? (size_t)(dot - name) : strlen(name);
    snprintf(out, sizeof ((mb_part *)0)->name, "%.*s", (int)n, name);
}

/* Index of name in a list of *count names, appended when absent (the caller sizes the list for
 * every name of every file). */
static uint32_t name_index(char (*names)[sizeof ((mb_part *)0)->name], size_t *count, const char *name)
{
    for (size_t i = 0; i < *count; ++i)
        if (!strcmp(names[i], name))
            return (uint32_t)i;
    snprintf(names[*count], sizeof names[0], "%s", name);
    return (uint32_t)(*count)++;
}

/* *dst = total zeroed elements of size bytes (at least one); 0 when out of memory. */
static int alloc_zeroed(void **dst, size_t total, size_t size)
{
    return (*dst = calloc(total ? total : 1, size)) != NULL;
}

/* Appends files[0..n) (loaded meshes) into *out, stems naming the parts of files that name none. */
static mb_result append_files(mb_mesh *files, char **paths, size_t n, mb_mesh *out, mb_error *err)
{
    size_t V = 0, T = 0, textures = 0, materials = 0, part_names = 0;
    int all_normals = 1, any_normals = 0, all_face_normals = 1, any_colors = 0, any_uvs = 0, any_materials = 0, any_bytes = 0;
    int any_texcoords[MB_TEXCOORD_SETS] = {0};
    for (size_t i = 0; i < n; ++i) {
        const mb_mesh *m = &files[i];
        if (V + m->vertex_count > UINT32_MAX)
            return mb_error_set(err, MB_ERR_INPUT, "%s: the part folder's files hold more than 2^32 vertices", paths[i]);
        V += m->vertex_count;
        T += m->triangle_count;
        textures += m->texture_file_count;
        materials += m->material_count + 1; /* its own, or "default" */
        part_names += m->part_count + 1;     /* its own, or its stem */
        all_normals &= m->normals != NULL;
        any_normals |= m->normals != NULL;
        all_face_normals &= m->face_normals != NULL;
        any_colors |= m->colors != NULL;
        any_uvs |= m->uvs != NULL;
        any_materials |= m->triangle_materials != NULL;
        any_bytes |= m->texture_file_bytes != NULL;
        for (int s = 0; s < MB_TEXCOORD_SETS; ++s)
            any_texcoords[s] |= m->texcoords[s] != NULL;
    }
    /* Normals for files that have none, where others have them: their own smooth normals, as
     * mb_mesh_load gives a file's vertices without a normal. */
    for (size_t i = 0; i < n && any_normals && !all_normals; ++i) {
        mb_mesh *m = &files[i];
        if (m->normals)
            continue;
        if (!(m->normals = malloc((m->vertex_count ? m->vertex_count : 1) * 3 * sizeof(float))))
            return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for normals", paths[i]);
        mb_result r = mb_mesh_vertex_normals(m, m->normals, err);
        if (r != MB_OK)
            return r;
    }
    mb_result r = mb_mesh_alloc(out, V, T, any_normals, any_colors, any_uvs, err);
    if (r != MB_OK)
        return r;
    char (*names)[sizeof ((mb_part *)0)->name] = calloc(part_names + materials, sizeof *names);
    int ok = names != NULL;
    if (ok && all_face_normals)
        ok = alloc_zeroed((void **)&out->face_normals, 3 * T, sizeof(float));
    if (ok)
        ok = alloc_zeroed((void **)&out->triangle_parts, T, sizeof(uint32_t));
    if (ok && any_materials)
        ok = alloc_zeroed((void **)&out->triangle_materials, T, sizeof(uint32_t)) &&
             alloc_zeroed((void **)&out->materials, materials, sizeof(mb_material));
    if (ok && textures)
        ok = alloc_zeroed((void **)&out->texture_files, textures, sizeof(char *)) &&
             (!any_bytes || (alloc_zeroed((void **)&out->texture_file_bytes, textures, sizeof(unsigned char *)) &&
                             alloc_zeroed((void **)&out->texture_file_sizes, textures, sizeof(size_t))));
    for (int s = 0; ok && s < MB_TEXCOORD_SETS; ++s)
        if (any_texcoords[s])
            ok = alloc_zeroed((void **)&out->texcoords[s], 6 * T, sizeof(float));
    if (!ok) {
        free(names);
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory joining the part folder's %zu files", n);
    }
    char (*material_names)[sizeof ((mb_part *)0)->name] = names + part_names;
    size_t v0 = 0, t0 = 0, x0 = 0, part_count = 0, material_count = 0;
    for (size_t i = 0; i < n; ++i) {
        mb_mesh *m = &files[i];
        const size_t nv = m->vertex_count, nt = m->triangle_count;
        memcpy(out->positions + 3 * v0, m->positions, 3 * nv * sizeof(double));
        if (out->normals)
            memcpy(out->normals + 3 * v0, m->normals, 3 * nv * sizeof(float));
        if (out->colors)
            for (size_t v = 0; v < nv; ++v)
                for (int c = 0; c < 4; ++c) /* glTF's default colour is white */
                    out->colors[4 * (v0 + v) + (size_t)c] = m->colors ? m->colors[4 * v + (size_t)c] : 1.0f;
        for (size_t k = 0; k < 3 * nt; ++k)
            out->indices[3 * t0 + k] = m->indices[k] + (uint32_t)v0;
        if (out->face_normals)
            memcpy(out->face_normals + 3 * t0, m->face_normals, 3 * nt * sizeof(float));
        if (out->uvs && m->uvs) /* a file without UVs keeps zeros: zero UV area, nothing baked */
            memcpy(out->uvs + 6 * t0, m->uvs, 6 * nt * sizeof(float));
        for (int s = 0; s < MB_TEXCOORD_SETS; ++s)
            if (out->texcoords[s] && m->texcoords[s])
                memcpy(out->texcoords[s] + 6 * t0, m->texcoords[s], 6 * nt * sizeof(float));
        /* Parts: the file's own names ("" is the file's stem), else the stem for all of it. */
        char stem[sizeof ((mb_part *)0)->name];
        file_stem(paths[i], stem);
        for (size_t t = 0; t < nt; ++t) {
            const char *name = m->triangle_parts && m->parts[m->triangle_parts[t]].name[0]
                                   ? m->parts[m->triangle_parts[t]].name : stem;
            out->triangle_parts[t0 + t] = name_index(names, &part_count, name);
        }
        /* Materials of one name are one material (the first file's), as in one OBJ's mtllib. */
        if (out->triangle_materials) {
            for (size_t t = 0; t < nt; ++t) {
                const mb_material *mat = m->triangle_materials ? &m->materials[m->triangle_materials[t]] : NULL;
                const size_t before = material_count;
                const uint32_t k = name_index(material_names, &material_count, mat ? mat->name : "default");
                if (material_count > before) {
                    mb_material *d = &out->materials[k];
                    if (mat) {
                        *d = *mat;
                        mb_texture_ref *refs[3] = {&d->base_color_texture, &d->roughness_texture, &d->metallic_texture};
                        for (int q = 0; q < 3; ++q)
                            if (refs[q]->file)
                                refs[q]->file += (int)x0;
                    } else { /* glTF's default material, as mb_mesh_load gives a file without one */
                        snprintf(d->name, sizeof d->name, "default");
                        d->base_color[0] = d->base_color[1] = d->base_color[2] = d->base_color[3] = 1.0f;
                        d->metallic = d->roughness = 1.0f;
                    }
                }
                out->triangle_materials[t0 + t] = k;
            }
        }
        for (size_t x = 0; x < m->texture_file_count; ++x) { /* moved, not copied */
            out->texture_files[x0 + x] = m->texture_files[x];
            m->texture_files[x] = NULL;
            if (m->texture_file_bytes) {
                out->texture_file_bytes[x0 + x] = m->texture_file_bytes[x];
                out->texture_file_sizes[x0 + x] = m->texture_file_sizes[x];
                m->texture_file_bytes[x] = NULL;
            }
        }
        x0 += m->texture_file_count;
        out->texture_file_count = x0;
        out->polygons_split += m->polygons_split;
        v0 += nv;
        t0 += nt;
    }
    out->material_count = material_count;
    if (!material_count) {
        free(out->materials);
        out->materials = NULL;
    }
    out->part_count = part_count;
    if (!(out->parts = calloc(part_count ? part_count : 1, sizeof *out->parts))) {
        free(names);
        mb_mesh_free(out);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory joining the part folder's %zu files", n);
    }
    for (size_t p = 0; p < part_count; ++p)
        memcpy(out->parts[p].name, names[p], sizeof names[p]);
    free(names);
    return MB_OK;
}

mb_result mb_mesh_load_folder(const char *dir, const mb_load_options *opts, mb_mesh *out, mb_error *err)
{
    memset(out, 0, sizeof *out);
    char **paths = NULL;
    size_t n = 0;
    mb_result r = mb_mesh_folder_files(dir, &paths, &n, err);
    if (r != MB_OK)
        return r;
    mb_mesh *files = calloc(n, sizeof *files);
    if (!files) {
        mb_mesh_folder_files_free(paths, n);
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", dir);
    }
    size_t flat = 0;
    for (size_t i = 0; i < n && r == MB_OK; ++i) {
        r = mb_mesh_load(paths[i], opts, &files[i], err);
        flat += files[i].face_normals != NULL;
    }
    /* One shading-normal layout for the whole: files read flat-shaded are read again smooth when
     * others are not. */
    if (r == MB_OK && flat && flat < n) {
        mb_load_options smooth = *opts; /* opts is not NULL: a flat-shaded read asked for it */
        smooth.flat_shading = 0;
        smooth.warning = NULL; /* said by the first read */
        for (size_t i = 0; i < n && r == MB_OK; ++i)
            if (files[i].face_normals) {
                mb_mesh_free(&files[i]);
                r = mb_mesh_load(paths[i], &smooth, &files[i], err);
            }
    }
    if (r == MB_OK)
        r = append_files(files, paths, n, out, err);
    for (size_t i = 0; i < n; ++i)
        mb_mesh_free(&files[i]);
    free(files);
    mb_mesh_folder_files_free(paths, n);
    return r;
}
