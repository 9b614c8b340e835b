/* normal_map.c - the high poly's tangent-space normal maps applied to its shading normal at a
 * hit (contract: pass.h, mb_normal_map_*): what the normal map, normal variance (and so
 * filtered smoothness) and the detail map read of a textured high poly.
 *
 * The frame is MikkTSpace's on the map's own UV set of the high poly (mesh/tangents.h, the one
 * piece that makes the low poly's frames too), over the corner normals the projection
 * interpolates (the scene's shading normals, or a flat-shaded mesh's face normals), rebuilt per
 * hit as a MikkTSpace shader does: normal and tangent interpolated and not renormalised,
 * bitangent w * cross(n, t); the map's vector m = 2 c - 1 (glTF: RGB linear, +Y up) with X and
 * Y times the material's scale, world = normalize(m.x t + m.y b + m.z n). A back-facing hit
 * whose normals the projection negated gets the world vector negated too.
 *
 * Filtering: the map is looked up over the sample position's footprint (hit_texture.c), its
 * texels unit vectors (mb_texture_ref.unit_vectors), so the filtered m's length c <= 1 is the
 * length of the mean of the normals under the footprint: the spread that normal variance must
 * see when the map's detail is finer than a position. The result keeps that as its length
 * (mb_pass_sample.normal[3]): 1 - s^2 (1 - c) at scale s, the small-angle rule (scaling the tilts by s scales 1 - c by
 * s^2), which is c at scale 1 and 1 (no spread) at scale 0. */
#include "bake/pass.h"

#include "bake/scene.h"
#include "mesh/tangents.h"

#include <math.h>
#include <stdlib.h>

struct mb_normal_map {
    mb_hit_textures lookups;
    const mb_scene *scene;
    float *tangents[MB_TEXCOORD_SETS]; /* 12 a triangle (per corner xyz, w) on each UV set a map samples */
};

void mb_normal_map_free(mb_normal_map *nm)
{
    if (!nm)
        return;
    for (int s = 0; s < MB_TEXCOORD_SETS; ++s)
        free(nm->tangents[s]);
    free(nm);
}

/* The corner normal of corner k of triangle t as the projection interpolates it. */
static const float *corner_normal(const mb_scene *scene, const mb_mesh *high, uint32_t t, int k)
{
    return scene->shading_normals ? scene->shading_normals + 3 * (size_t)high->indices[3 * (size_t)t + (size_t)k]
                                  : scene->face_normals + 3 * (size_t)t;
}

mb_result mb_normal_map_open(const mb_bake_setup *setup, mb_normal_map **out, mb_error *err)
{
    *out = NULL;
    const mb_mesh *high = setup->high;
    int sets[MB_TEXCOORD_SETS] = {0}, any = 0;
    for (size_t i = 0; high && i < high->material_count; ++i) {
        const mb_texture_ref *ref = &high->materials[i].normal_texture;
        if (!ref->file)
            continue;
        if (ref->texcoord < 0 || ref->texcoord >= MB_TEXCOORD_SETS || !high->texcoords[ref->texcoord])
            return mb_error_set(err, MB_ERR_USAGE, "high poly: material '%s' has a normal map on TEXCOORD_%d, which "
                                "the mesh was loaded without (mb_load_options.texture_uvs)",
                                high->materials[i].name, ref->texcoord);
        sets[ref->texcoord] = any = 1;
    }
    if (!any)
        return MB_OK;
    const size_t nt = high->triangle_count;
    mb_normal_map *nm = calloc(1, sizeof *nm);
    float *normals = malloc((nt ? nt : 1) * 9 * sizeof *normals);
    if (!nm || !normals) {
        free(normals);
        mb_normal_map_free(nm);
        return mb_error_set(err, MB_ERR_NOMEM, "normal map: out of memory for %zu high-poly triangles", nt);
    }
    nm->scene = setup->projector->scene;
    for (size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c)
                normals[9 * t + 3 * (size_t)k + (size_t)c] = corner_normal(nm->scene, high, (uint32_t)t, k)[c];
    mb_result r = MB_OK;
    for (int s = 0; s < MB_TEXCOORD_SETS && r == MB_OK; ++s) {
        if (!sets[s])
            continue;
        if (!(nm->tangents[s] = malloc((nt ? nt : 1) * 12 * sizeof(float))))
            r = mb_error_set(err, MB_ERR_NOMEM, "normal map: out of memory for %zu high-poly triangles", nt);
        else
            r = mb_mesh_corner_tangents_of(high, high->texcoords[s], normals, nm->tangents[s], err);
    }
    free(normals);
    if (r == MB_OK)
        r = mb_hit_textures_open(setup, &nm->lookups, err);
    for (size_t i = 0; r == MB_OK && i < high->material_count; ++i)
        r = mb_hit_textures_reserve(setup, &high->materials[i].normal_texture, err);
    if (r != MB_OK) {
        mb_normal_map_free(nm);
        return r;
    }
    *out = nm;
    return MB_OK;
}

void mb_normal_map_apply(mb_normal_map *nm, const mb_bake_setup *setup, double position_side,
                         const mb_texel_sample *low, const mb_surface_hit *hit, double n[4])
{
    for (int c = 0; c < 3; ++c)
        n[c] = hit->shading_normal[c];
    n[3] = 1.0;
    const mb_material *mat = nm ? mb_triangle_material(setup->high, hit->triangle) : NULL;
    if (!mat || !mat->normal_texture.file)
        return;
    float texel[3];
    mb_hit_texture_value(setup, &nm->lookups, position_side, low, hit, &mat->normal_texture, 3, texel);
    const double s = mat->normal_scale;
    double m[3], length = 0;
    for (int c = 0; c < 3; ++c)
        m[c] = 2.0 * texel[c] - 1.0, length += m[c] * m[c];
    length = sqrt(length);
    if (!(length > 0))
        return;
    const double spread = 1.0 - (length < 1.0 ? length : 1.0), kept = 1.0 - s * s * spread;
    m[0] *= s, m[1] *= s;

    double w[3], N[3] = {0, 0, 0}, T[3] = {0, 0, 0}, sign = 0;
    mb_hit_weights(hit, w);
    const float *tangents = nm->tangents[mat->normal_texture.texcoord] + 12 * (size_t)hit->triangle;
    for (int k = 0; k < 3; ++k) {
        const float *cn = corner_normal(nm->scene, setup->high, hit->triangle, k);
        for (int c = 0; c < 3; ++c) {
            N[c] += w[k] * cn[c];
            T[c] += w[k] * tangents[4 * k + c];
        }
        sign += w[k] * tangents[4 * k + 3];
    }
    sign = sign < 0 ? -1.0 : 1.0;
    const double B[3] = {sign * (N[1] * T[2] - N[2] * T[1]), sign * (N[2] * T[0] - N[0] * T[2]),
                         sign * (N[0] * T[1] - N[1] * T[0])};
    double v[3], vl = 0, facing = 0;
    for (int c = 0; c < 3; ++c) {
        v[c] = m[0] * T[c] + m[1] * B[c] + m[2] * N[c];
        vl += v[c] * v[c];
        facing += N[c] * hit->shading_normal[c];
    }
    vl = sqrt(vl);
    if (!(vl > 0))
        return;
    const double f = (facing < 0 ? -1.0 : 1.0) / vl;
    for (int c = 0; c < 3; ++c)
        n[c] = v[c] * f;
    n[3] = kept > 0 ? kept : 0.0;
}

mb_result mb_normal_map_finish(const mb_bake_setup *setup, mb_normal_map *nm, mb_error *err)
{
    return mb_hit_textures_finish(setup, nm ? &nm->lookups : NULL, err);
}
