/* mesh.c - the mb_mesh model: allocation, deep copy, rigid/scale transform and the invariant
 * check every loader result passes through. */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include "maskbake.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void mb_mesh_free(mb_mesh *mesh)
{
    if (!mesh)
        return;
    free(mesh->positions);
    free(mesh->normals);
    free(mesh->face_normals);
    free(mesh->colors);
    free(mesh->indices);
    free(mesh->uvs);
    free(mesh->triangle_materials);
    free(mesh->materials);
    for (size_t i = 0; i < mesh->texture_file_count; ++i) {
        free(mesh->texture_files[i]);
        if (mesh->texture_file_bytes)
            free(mesh->texture_file_bytes[i]);
    }
    free(mesh->texture_files);
    free(mesh->texture_file_bytes);
    free(mesh->texture_file_sizes);
    for (int s = 0; s < MB_TEXCOORD_SETS; ++s)
        free(mesh->texcoords[s]);
    free(mesh->triangle_parts);
    free(mesh->parts);
    memset(mesh, 0, sizeof *mesh);
}

/* calloc of count * size elements that reports overflow as failure (count*size may wrap on
 * absurd header counts from a hostile file). A zero count still yields a valid pointer. */
static void *alloc_array(size_t count, size_t size)
{
    if (size && count > SIZE_MAX / size)
        return NULL;
    return calloc(count ? count : 1, size);
}

mb_result mb_mesh_alloc(mb_mesh *mesh, size_t vertex_count, size_t triangle_count,
                        int with_normals, int with_colors, int with_uvs, mb_error *err)
{
    memset(mesh, 0, sizeof *mesh);
    mesh->vertex_count = vertex_count;
    mesh->triangle_count = triangle_count;
    int ok = 1;
    if (vertex_count > SIZE_MAX / 4 || triangle_count > SIZE_MAX / 6)
        ok = 0;
    if (ok) {
        mesh->positions = alloc_array(3 * vertex_count, sizeof(double));
        mesh->indices = alloc_array(3 * triangle_count, sizeof(uint32_t));
        ok = mesh->positions && mesh->indices;
    }
    if (ok && with_normals)
        ok = (mesh->normals = alloc_array(3 * vertex_count, sizeof(float))) != NULL;
    if (ok && with_colors)
        ok = (mesh->colors = alloc_array(4 * vertex_count, sizeof(float))) != NULL;
    if (ok && with_uvs)
        ok = (mesh->uvs = alloc_array(6 * triangle_count, sizeof(float))) != NULL;
    if (!ok) {
        mb_mesh_free(mesh);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory allocating a mesh of %zu vertices, %zu triangles",
                            vertex_count, triangle_count);
    }
    return MB_OK;
}

/* Copies an optional array; returns 0 only when a non-NULL source could not be copied. */
static int dup_array(void **dst, const void *src, size_t count, size_t size)
{
    *dst = NULL;
    if (!src)
        return 1;
    *dst = alloc_array(count, size);
    if (!*dst)
        return 0;
    if (count)
        memcpy(*dst, src, count * size);
    return 1;
}

/* Copies src's texture file names and embedded images into m (m's lists empty before); 0 when
 * out of memory. */
static int dup_texture_files(mb_mesh *m, const mb_mesh *src)
{
    const size_t n = src->texture_file_count;
    if (!n)
        return 1;
    if (!(m->texture_files = alloc_array(n, sizeof(char *))) ||
        (src->texture_file_bytes && (!(m->texture_file_bytes = alloc_array(n, sizeof(unsigned char *))) ||
                                     !dup_array((void **)&m->texture_file_sizes, src->texture_file_sizes, n,
                                                sizeof(size_t)))))
        return 0;
    for (; m->texture_file_count < n; ++m->texture_file_count) {
        const size_t i = m->texture_file_count;
        if (!(m->texture_files[i] = strdup(src->texture_files[i])))
            return 0;
        if (m->texture_file_bytes &&
            !dup_array((void **)&m->texture_file_bytes[i], src->texture_file_bytes[i], src->texture_file_sizes[i], 1))
            return 0;
    }
    return 1;
}

mb_result mb_mesh_copy(const mb_mesh *src, mb_mesh *dst, mb_error *err)
{
    mb_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = src->vertex_count;
    m.triangle_count = src->triangle_count;
    m.material_count = src->material_count;
    m.part_count = src->part_count;
    m.polygons_split = src->polygons_split;
    size_t nv = src->vertex_count, nt = src->triangle_count;
    int ok = dup_array((void **)&m.positions, src->positions, 3 * nv, sizeof(double)) &&
             dup_array((void **)&m.normals, src->normals, 3 * nv, sizeof(float)) &&
             dup_array((void **)&m.face_normals, src->face_normals, 3 * nt, sizeof(float)) &&
             dup_array((void **)&m.colors, src->colors, 4 * nv, sizeof(float)) &&
             dup_array((void **)&m.indices, src->indices, 3 * nt, sizeof(uint32_t)) &&
             dup_array((void **)&m.uvs, src->uvs, 6 * nt, sizeof(float)) &&
             dup_array((void **)&m.triangle_materials, src->triangle_materials, nt, sizeof(uint32_t)) &&
             dup_array((void **)&m.materials, src->materials, src->material_count, sizeof(mb_material)) &&
             dup_array((void **)&m.triangle_parts, src->triangle_parts, nt, sizeof(uint32_t)) &&
             dup_array((void **)&m.parts, src->parts, src->part_count, sizeof(mb_part)) &&
             dup_texture_files(&m, src);
    for (int s = 0; ok && s < MB_TEXCOORD_SETS; ++s)
        ok = dup_array((void **)&m.texcoords[s], src->texcoords[s], 6 * nt, sizeof(float));
    if (!ok) {
        mb_mesh_free(&m);
        memset(dst, 0, sizeof *dst);
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory copying a mesh of %zu triangles", nt);
    }
    *dst = m;
    return MB_OK;
}

mb_result mb_mesh_select_triangles(const mb_mesh *src, const unsigned char *keep, mb_mesh *dst, mb_error *err)
{
    memset(dst, 0, sizeof *dst);
    size_t nt = 0, nv = 0;
    for (size_t t = 0; t < src->triangle_count; ++t)
        nt += keep[t] != 0;
    if (nt == 0)
        return mb_error_set(err, MB_ERR_USAGE, "no triangle selected of %zu", src->triangle_count);
    uint32_t *new_index = alloc_array(src->vertex_count, sizeof *new_index);
    if (!new_index)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory selecting from %zu vertices", src->vertex_count);
    for (size_t v = 0; v < src->vertex_count; ++v)
        new_index[v] = UINT32_MAX;
    for (size_t t = 0; t < src->triangle_count; ++t)
        for (int k = 0; keep[t] && k < 3; ++k)
            new_index[src->indices[3 * t + (size_t)k]] = 0;
    for (size_t v = 0; v < src->vertex_count; ++v)
        if (new_index[v] == 0)
            new_index[v] = (uint32_t)nv++;
    mb_mesh m;
    mb_result r = mb_mesh_alloc(&m, nv, nt, src->normals != NULL, src->colors != NULL, src->uvs != NULL, err);
    if (r == MB_OK && src->face_normals && !(m.face_normals = alloc_array(3 * nt, sizeof(float)))) {
        mb_mesh_free(&m);
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory selecting %zu triangles", nt);
    }
    if (r == MB_OK && src->triangle_materials &&
        (!(m.triangle_materials = alloc_array(nt, sizeof(uint32_t))) ||
         !dup_array((void **)&m.materials, src->materials, src->material_count, sizeof(mb_material)))) {
        mb_mesh_free(&m);
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory selecting %zu triangles", nt);
    }
    if (r == MB_OK && src->triangle_parts &&
        (!(m.triangle_parts = alloc_array(nt, sizeof(uint32_t))) ||
         !dup_array((void **)&m.parts, src->parts, src->part_count, sizeof(mb_part)))) {
        mb_mesh_free(&m);
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory selecting %zu triangles", nt);
    }
    int ok = r == MB_OK && dup_texture_files(&m, src);
    for (int s = 0; ok && s < MB_TEXCOORD_SETS; ++s)
        ok = !src->texcoords[s] || (m.texcoords[s] = alloc_array(6 * nt, sizeof(float))) != NULL;
    if (r == MB_OK && !ok) {
        mb_mesh_free(&m);
        r = mb_error_set(err, MB_ERR_NOMEM, "out of memory selecting %zu triangles", nt);
    }
    if (r != MB_OK) {
        free(new_index);
        return r;
    }
    m.material_count = m.materials ? src->material_count : 0;
    m.part_count = m.parts ? src->part_count : 0;
    for (size_t v = 0; v < src->vertex_count; ++v) {
        size_t w = new_index[v];
        if (w == UINT32_MAX)
            continue;
        memcpy(m.positions + 3 * w, src->positions + 3 * v, 3 * sizeof(double));
        if (src->normals)
            memcpy(m.normals + 3 * w, src->normals + 3 * v, 3 * sizeof(float));
        if (src->colors)
            memcpy(m.colors + 4 * w, src->colors + 4 * v, 4 * sizeof(float));
    }
    for (size_t t = 0, o = 0; t < src->triangle_count; ++t) {
        if (!keep[t])
            continue;
        for (int k = 0; k < 3; ++k)
            m.indices[3 * o + (size_t)k] = new_index[src->indices[3 * t + (size_t)k]];
        if (src->uvs)
            memcpy(m.uvs + 6 * o, src->uvs + 6 * t, 6 * sizeof(float));
        for (int s = 0; s < MB_TEXCOORD_SETS; ++s)
            if (src->texcoords[s])
                memcpy(m.texcoords[s] + 6 * o, src->texcoords[s] + 6 * t, 6 * sizeof(float));
        if (m.triangle_materials)
            m.triangle_materials[o] = src->triangle_materials[t];
        if (m.triangle_parts)
            m.triangle_parts[o] = src->triangle_parts[t];
        if (m.face_normals)
            memcpy(m.face_normals + 3 * o, src->face_normals + 3 * t, 3 * sizeof(float));
        ++o;
    }
    free(new_index);
    *dst = m;
    return MB_OK;
}

void mb_mesh_transform(mb_mesh *mesh, double scale, const double rotation[9], const double translation[3])
{
    static const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double *R = rotation ? rotation : identity;
    const double t[3] = {translation ? translation[0] : 0, translation ? translation[1] : 0,
                         translation ? translation[2] : 0};
    for (size_t i = 0; i < mesh->vertex_count; ++i) {
        double *p = mesh->positions + 3 * i;
        double x = p[0], y = p[1], z = p[2];
        for (int r = 0; r < 3; ++r)
            p[r] = scale * (R[3 * r] * x + R[3 * r + 1] * y + R[3 * r + 2] * z) + t[r];
    }
    /* A negative scale mirrors the mesh, which reverses the direction normals must point to
     * stay consistent with the (now reversed) winding; the magnitude of scale does not matter. */
    double sign = scale < 0 ? -1.0 : 1.0;
    float *normals = mesh->normals ? mesh->normals : mesh->face_normals;
    const size_t count = mesh->normals ? mesh->vertex_count : mesh->face_normals ? mesh->triangle_count : 0;
    for (size_t i = 0; i < count; ++i) {
        float *n = normals + 3 * i;
        double x = n[0], y = n[1], z = n[2], q[3];
        for (int r = 0; r < 3; ++r)
            q[r] = sign * (R[3 * r] * x + R[3 * r + 1] * y + R[3 * r + 2] * z);
        double len = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        if (len > 0)
            for (int r = 0; r < 3; ++r)
                n[r] = (float)(q[r] / len);
    }
}

mb_result mb_mesh_validate(const mb_mesh *mesh, const char *path, int require_uvs, mb_error *err)
{
    const char *name = path ? path : "mesh";
    if (mesh->triangle_count == 0)
        return mb_error_set(err, MB_ERR_INPUT, "%s: no triangles", name);
    if (mesh->vertex_count == 0 || !mesh->positions || !mesh->indices)
        return mb_error_set(err, MB_ERR_INPUT, "%s: no vertices", name);
    if (mesh->vertex_count > UINT32_MAX)
        return mb_error_set(err, MB_ERR_INPUT, "%s: %zu vertices exceed the 32-bit index limit", name,
                            mesh->vertex_count);
    for (size_t i = 0; i < 3 * mesh->vertex_count; ++i)
        if (!isfinite(mesh->positions[i]))
            return mb_error_set(err, MB_ERR_INPUT, "%s: vertex %zu has a non-finite coordinate", name, i / 3);
    for (size_t i = 0; i < 3 * mesh->triangle_count; ++i)
        if (mesh->indices[i] >= mesh->vertex_count)
            return mb_error_set(err, MB_ERR_INPUT, "%s: triangle %zu uses vertex %u, but there are only %zu vertices",
                                name, i / 3, (unsigned)mesh->indices[i], mesh->vertex_count);
    if (mesh->uvs) {
        for (size_t i = 0; i < 6 * mesh->triangle_count; ++i)
            if (!isfinite(mesh->uvs[i]))
                return mb_error_set(err, MB_ERR_INPUT, "%s: triangle %zu has a non-finite UV", name, i / 6);
    } else if (require_uvs) {
        return mb_error_set(err, MB_ERR_INPUT, "%s: the mesh has no UVs (a low poly needs UV set 0)", name);
    }
    if (mesh->triangle_materials)
        for (size_t i = 0; i < mesh->triangle_count; ++i)
            if (mesh->triangle_materials[i] >= mesh->material_count)
                return mb_error_set(err, MB_ERR_INPUT, "%s: triangle %zu uses material %u, but there are only %zu",
                                    name, i, (unsigned)mesh->triangle_materials[i], mesh->material_count);
    for (int s = 0; s < MB_TEXCOORD_SETS; ++s)
        for (size_t i = 0; mesh->texcoords[s] && i < 6 * mesh->triangle_count; ++i)
            if (!isfinite(mesh->texcoords[s][i]))
                return mb_error_set(err, MB_ERR_INPUT, "%s: triangle %zu has a non-finite TEXCOORD_%d", name, i / 6, s);
    for (size_t i = 0; mesh->materials && i < mesh->material_count; ++i) {
        const mb_texture_ref *refs[3] = {&mesh->materials[i].base_color_texture, &mesh->materials[i].roughness_texture,
                                         &mesh->materials[i].metallic_texture};
        for (int k = 0; k < 3; ++k)
            if (refs[k]->file < 0 || (size_t)refs[k]->file > mesh->texture_file_count || refs[k]->texcoord < 0 ||
                refs[k]->texcoord >= MB_TEXCOORD_SETS || refs[k]->channel < 0 || refs[k]->channel > 3)
                return mb_error_set(err, MB_ERR_INPUT, "%s: material %zu ('%s') has a texture reference out of range",
                                    name, i, mesh->materials[i].name);
    }
    if (mesh->triangle_parts)
        for (size_t i = 0; i < mesh->triangle_count; ++i)
            if (mesh->triangle_parts[i] >= mesh->part_count)
                return mb_error_set(err, MB_ERR_INPUT, "%s: triangle %zu is in part %u, but there are only %zu", name,
                                    i, (unsigned)mesh->triangle_parts[i], mesh->part_count);
    return MB_OK;
}

const char *mb_texture_slot_name(mb_texture_slot slot)
{
    switch (slot) {
    case MB_TEXTURE_BASE_COLOR: return "baseColorTexture";
    case MB_TEXTURE_METALLIC_ROUGHNESS: return "metallicRoughnessTexture";
    case MB_TEXTURE_NORMAL: return "normalTexture";
    case MB_TEXTURE_OCCLUSION: return "occlusionTexture";
    case MB_TEXTURE_EMISSIVE: return "emissiveTexture";
    case MB_TEXTURE_NONE: break;
    }
    return "none";
}
