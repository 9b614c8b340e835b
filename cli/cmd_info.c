/* cmd_info.c - `maskbake info FILE`: what a mesh file holds and what is wrong with it, as text
 * or as one JSON object for build scripts. All facts come from the library (mb_mesh_load,
 * mb_mesh_compute_stats, mb_raster_uv_overlap); this file only formats them. */
#define _POSIX_C_SOURCE 200809L
#include "cli/cli.h"

#include <getopt.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *const cmd = "info";

/* Resolution of the UV overlap estimate: fine enough to see islands a few texels wide at the
 * atlas sizes maskbake bakes, cheap enough to run on every info call. */
#define MB_INFO_OVERLAP_RES 1024

static void print_help(void)
{
    printf("usage: maskbake info FILE [--json] [--uv-set N]\n"
           "\n"
           "Prints facts about a mesh file: triangle and vertex counts, bounding box, which\n"
           "attributes it has (UVs, normals, colours, materials), UV bounds, the fraction of\n"
           "UV-covered texels that more than one triangle covers (at %dx%d), degenerate\n"
           "triangles in 3D and in UV, boundary and non-manifold edges (vertices welded by\n"
           "exact position), faces a manifold surface cannot hold,\n"
           "polygons it triangulated, and the materials with the textures each reads. For a\n"
           "flat-shaded OBJ (one normal\n"
           "on every corner of each face) also the vertices it loads with as a high poly.\n"
           "\n"
           "FILE         .obj .ply .off .stl .gltf or .glb (by extension, any case)\n"
           "\n"
           "options:\n"
           "  --json     print one JSON object instead of text; keys: file, triangles,\n"
           "             vertices, has_uv, has_normals, has_colors, has_materials,\n"
           "             bbox_min, bbox_max, bbox_diagonal, uv_min, uv_max,\n"
           "             uv_overlap_fraction (null without UVs), degenerate_triangles,\n"
           "             degenerate_uv_triangles, boundary_edges, nonmanifold_edges,\n"
           "             nonmanifold_faces, polygons_split, flat_shaded_high_vertices\n"
           "             (null unless a flat-shaded OBJ), uv_set, materials (array of\n"
           "             name, base_color, metallic, roughness, triangles, uv_texture,\n"
           "             uv_texture_set, uv_transform: the 2x3 KHR_texture_transform matrix\n"
           "             applied to the material's UVs, or null; textures: array of slot\n"
           "             (base_color, metallic_roughness, roughness, metallic, normal),\n"
           "             file, texcoord, embedded, found)\n"
           "  --uv-set N which UV set to report (glTF TEXCOORD_N; default 0); a set the\n"
           "             file does not have is exit 3\n"
           "  -h, --help this text\n"
           "\n"
           "UVs are reported in glTF's convention (origin top-left, v down): OBJ, PLY and\n"
           "OFF UVs are flipped on load (v' = 1 - v). glTF UVs are reported as the bake\n"
           "uses them: with the KHR_texture_transform of each material's base-colour\n"
           "texture (else its first texture) applied when that texture samples the set.\n"
           "\n"
           "exit codes: 0 ok, 2 usage error, 3 the file is missing or not a valid mesh,\n"
           "4 the output could not be written, 1 other failures\n"
           "\n"
           "examples:\n"
           "  maskbake info sculpt.ply\n"
           "  maskbake info low.glb --json | python3 -m json.tool\n",
           MB_INFO_OVERLAP_RES, MB_INFO_OVERLAP_RES);
}

static json_t *json_vec(const double *v, int n)
{
    json_t *a = json_array();
    for (int i = 0; i < n; ++i)
        json_array_append_new(a, json_real(v[i]));
    return a;
}

static json_t *json_vecf(const float *v, int n)
{
    double d[6];
    for (int i = 0; i < n; ++i)
        d[i] = v[i];
    return json_vec(d, n);
}


/* One texture a material reads, as info lists it. */
typedef struct info_texture {
    const char *slot;   /* base_color, metallic_roughness (one image for both), roughness, metallic, normal */
    const char *file;   /* the mesh's texture file (FILE#imageN.ext for an embedded image) */
    int texcoord;
    int embedded;       /* its bytes are in the mesh file */
    int found;          /* embedded, or a readable regular file */
} info_texture;

/* The textures material m of mesh reads into out[5]; returns how many. Roughness and metallic
 * reading one image on one UV set are one entry. */
static int material_textures(const mb_mesh *mesh, const mb_material *m, info_texture out[5])
{
    const mb_texture_ref *rough = &m->roughness_texture, *metal = &m->metallic_texture;
    const int shared = rough->file && rough->file == metal->file && rough->texcoord == metal->texcoord;
    const struct {
        const char *slot;
        const mb_texture_ref *ref;
    } uses[5] = {{"base_color", &m->base_color_texture},
                 {shared ? "metallic_roughness" : "roughness", rough},
                 {"metallic", shared ? NULL : metal},
                 {"normal", &m->normal_texture},
                 {"occlusion", &m->occlusion_texture}};
    int n = 0;
    for (int k = 0; k < 5; ++k) {
        const mb_texture_ref *ref = uses[k].ref;
        if (!ref || ref->file < 1 || (size_t)ref->file > mesh->texture_file_count)
            continue;
        const size_t f = (size_t)ref->file - 1;
        info_texture *t = &out[n++];
        struct stat st;
        t->slot = uses[k].slot;
        t->file = mesh->texture_files[f];
        t->texcoord = ref->texcoord;
        t->embedded = mesh->texture_file_bytes && mesh->texture_file_bytes[f];
        t->found = t->embedded || (stat(t->file, &st) == 0 && S_ISREG(st.st_mode) && access(t->file, R_OK) == 0);
    }
    return n;
}

/* Triangles that use material m. */
static size_t material_triangles(const mb_mesh *mesh, size_t m)
{
    size_t n = 0;
    for (size_t t = 0; mesh->triangle_materials && t < mesh->triangle_count; ++t)
        n += mesh->triangle_materials[t] == m;
    return n;
}

/* A flat-shaded OBJ (one normal on every corner of each face) loads differently as a high poly
 * (mb_load_options.flat_shading): its vertex count that way, or 0 when it is not one. The file
 * is read again only when the mesh as loaded already has equal normals on every triangle's
 * corners, so a smooth-shaded OBJ is parsed once. */
static size_t flat_shaded_vertices(const char *path, const mb_mesh *mesh, const mb_load_options *lo)
{
    if (!mesh->normals || mb_mesh_format_from_path(path) != MB_MESH_FORMAT_OBJ)
        return 0;
    for (size_t t = 0; t < mesh->triangle_count; ++t) {
        const float *n0 = mesh->normals + 3 * (size_t)mesh->indices[3 * t];
        const float *n1 = mesh->normals + 3 * (size_t)mesh->indices[3 * t + 1];
        const float *n2 = mesh->normals + 3 * (size_t)mesh->indices[3 * t + 2];
        if (memcmp(n0, n1, 3 * sizeof *n0) || memcmp(n0, n2, 3 * sizeof *n0))
            return 0;
    }
    mb_load_options flo = *lo;
    flo.flat_shading = 1;
    flo.warning = NULL; /* said by the first load */
    mb_mesh flat;
    mb_error err = {{0}};
    const size_t n = mb_mesh_load(path, &flo, &flat, &err) == MB_OK && flat.face_normals ? flat.vertex_count : 0;
    mb_mesh_free(&flat); /* a failed load leaves it zeroed */
    return n;
}

static json_t *info_json(const char *path, const mb_mesh *mesh, const mb_mesh_stats *s, int have_overlap,
                         double overlap, int uv_set, size_t flat_vertices)
{
    json_t *o = json_object();
    json_object_set_new(o, "file", json_string(path));
    json_object_set_new(o, "triangles", json_integer((json_int_t)s->triangles));
    json_object_set_new(o, "vertices", json_integer((json_int_t)s->vertices));
    json_object_set_new(o, "has_uv", json_boolean(s->has_uv));
    json_object_set_new(o, "has_normals", json_boolean(s->has_normals));
    json_object_set_new(o, "has_colors", json_boolean(s->has_colors));
    json_object_set_new(o, "has_materials", json_boolean(s->material_count > 0));
    json_object_set_new(o, "bbox_min", json_vec(s->bbox_min, 3));
    json_object_set_new(o, "bbox_max", json_vec(s->bbox_max, 3));
    json_object_set_new(o, "bbox_diagonal", json_real(s->bbox_diagonal));
    json_object_set_new(o, "uv_min", s->has_uv ? json_vecf(s->uv_min, 2) : json_null());
    json_object_set_new(o, "uv_max", s->has_uv ? json_vecf(s->uv_max, 2) : json_null());
    json_object_set_new(o, "uv_overlap_fraction", have_overlap ? json_real(overlap) : json_null());
    json_object_set_new(o, "degenerate_triangles", json_integer((json_int_t)s->degenerate_triangles));
    json_object_set_new(o, "degenerate_uv_triangles", json_integer((json_int_t)s->degenerate_uv_triangles));
    json_object_set_new(o, "boundary_edges", json_integer((json_int_t)s->boundary_edges));
    json_object_set_new(o, "nonmanifold_edges", json_integer((json_int_t)s->nonmanifold_edges));
    json_object_set_new(o, "nonmanifold_faces", json_integer((json_int_t)s->nonmanifold_faces));
    json_object_set_new(o, "polygons_split", json_integer((json_int_t)mesh->polygons_split));
    json_object_set_new(o, "flat_shaded_high_vertices",
                        flat_vertices ? json_integer((json_int_t)flat_vertices) : json_null());
    json_object_set_new(o, "uv_set", json_integer(uv_set));
    json_t *mats = json_array();
    for (size_t i = 0; i < mesh->material_count; ++i) {
        const mb_material *m = mesh->materials + i;
        json_t *jm = json_object();
        json_object_set_new(jm, "name", json_stringn(m->name, strnlen(m->name, sizeof m->name)));
        json_object_set_new(jm, "base_color", json_vecf(m->base_color, 4));
        json_object_set_new(jm, "metallic", json_real(m->metallic));
        json_object_set_new(jm, "roughness", json_real(m->roughness));
        json_object_set_new(jm, "triangles", json_integer((json_int_t)material_triangles(mesh, i)));
        json_object_set_new(jm, "uv_texture", m->uv_texture ? json_string(mb_texture_slot_name(m->uv_texture)) : json_null());
        json_object_set_new(jm, "uv_texture_set", json_integer(m->uv_texture_set));
        json_object_set_new(jm, "uv_transform", m->uv_transform_applied ? json_vecf(m->uv_transform, 6) : json_null());
        info_texture tex[5];
        const int nt = material_textures(mesh, m, tex);
        json_t *jt = json_array();
        for (int k = 0; k < nt; ++k) {
            json_t *t = json_object();
            json_object_set_new(t, "slot", json_string(tex[k].slot));
            json_object_set_new(t, "file", json_string(tex[k].file));
            json_object_set_new(t, "texcoord", json_integer(tex[k].texcoord));
            json_object_set_new(t, "embedded", json_boolean(tex[k].embedded));
            json_object_set_new(t, "found", json_boolean(tex[k].found));
            json_array_append_new(jt, t);
        }
        json_object_set_new(jm, "textures", jt);
        json_array_append_new(mats, jm);
    }
    json_object_set_new(o, "materials", mats);
    return o;
}

static void info_text(const char *path, const mb_mesh *mesh, const mb_mesh_stats *s, int have_overlap,
                      double overlap, int uv_set, size_t flat_vertices)
{
    printf("file:             %s\n", path);
    printf("triangles:        %zu\n", s->triangles);
    printf("vertices:         %zu\n", s->vertices);
    printf("bounding box:     min (%g, %g, %g)  max (%g, %g, %g)  diagonal %g\n", s->bbox_min[0], s->bbox_min[1],
           s->bbox_min[2], s->bbox_max[0], s->bbox_max[1], s->bbox_max[2], s->bbox_diagonal);
    char attrs[64] = "";
    if (s->has_uv) strcat(attrs, " uv");
    if (s->has_normals) strcat(attrs, " normals");
    if (s->has_colors) strcat(attrs, " colors");
    if (s->material_count) strcat(attrs, " materials");
    printf("attributes:       %s\n", attrs[0] ? attrs + 1 : "none");
    if (flat_vertices)
        printf("flat-shaded:      one normal a face; as a high poly it loads with %zu vertices\n", flat_vertices);
    if (s->has_uv) {
        printf("uv set:           %d\n", uv_set);
        printf("uv bounds:        (%g, %g) - (%g, %g)\n", s->uv_min[0], s->uv_min[1], s->uv_max[0], s->uv_max[1]);
        if (have_overlap)
            printf("uv overlap:       %.2f%% of covered texels (at %dx%d)\n", 100.0 * overlap,
                   MB_INFO_OVERLAP_RES, MB_INFO_OVERLAP_RES);
        else
            printf("uv overlap:       unknown\n");
    }
    printf("degenerate:       %zu triangles in 3D", s->degenerate_triangles);
    if (s->has_uv)
        printf(", %zu in UV", s->degenerate_uv_triangles);
    printf("\n");
    printf("boundary edges:   %zu\n", s->boundary_edges);
    printf("non-manifold:     %zu edges, %zu faces a manifold surface cannot hold\n", s->nonmanifold_edges,
           s->nonmanifold_faces);
    printf("polygons split:   %zu\n", mesh->polygons_split);
    printf("materials:        %zu\n", mesh->material_count);
    for (size_t i = 0; i < mesh->material_count; ++i) {
        const mb_material *m = mesh->materials + i;
        printf("  [%zu] %-20.*s base colour (%g, %g, %g, %g)  metallic %g  roughness %g  %zu triangles\n", i,
               (int)sizeof m->name, m->name[0] ? m->name : "(unnamed)", m->base_color[0], m->base_color[1],
               m->base_color[2], m->base_color[3], m->metallic, m->roughness, material_triangles(mesh, i));
        if (m->uv_texture) {
            printf("       uv: %s (TEXCOORD_%d)", mb_texture_slot_name(m->uv_texture), m->uv_texture_set);
            if (m->uv_transform_applied)
                printf(", KHR_texture_transform applied: u' = %g u + %g v + %g, v' = %g u + %g v + %g",
                       m->uv_transform[0], m->uv_transform[1], m->uv_transform[2], m->uv_transform[3],
                       m->uv_transform[4], m->uv_transform[5]);
            else if (m->uv_texture_set != uv_set)
                printf(", not the set reported (its transform, if any, is not applied)");
            printf("\n");
        }
        info_texture tex[5];
        const int nt = material_textures(mesh, m, tex);
        for (int k = 0; k < nt; ++k)
            printf("       texture %-18s TEXCOORD_%d  %s  (%s)\n", tex[k].slot, tex[k].texcoord, tex[k].file,
                   tex[k].embedded ? "embedded" : tex[k].found ? "found" : "missing");
    }
}

int mb_cmd_info(int argc, char **argv)
{
    enum { OPT_JSON = 1000, OPT_UV_SET };
    static const struct option long_options[] = {
        {"json", no_argument, NULL, OPT_JSON},
        {"uv-set", required_argument, NULL, OPT_UV_SET},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    int json = 0, uv_set = 0, c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":h", long_options, NULL)) != -1) {
        switch (c) {
        case OPT_JSON: json = 1; break;
        case OPT_UV_SET: {
            char *end = NULL;
            long v = strtol(optarg, &end, 10);
            if (!*optarg || *end || v < 0 || v > 255)
                return mb_cli_usage_error(cmd, "--uv-set needs a UV set number 0..255, got '%s'", optarg);
            uv_set = (int)v;
            break;
        }
        case 'h': print_help(); return 0;
        case ':': return mb_cli_usage_error(cmd, "option '%s' needs a value", argv[optind - 1]);
        default: return mb_cli_usage_error(cmd, "unknown option '%s'", argv[optind - 1]);
        }
    }
    if (optind >= argc)
        return mb_cli_usage_error(cmd, "no mesh file given");
    if (optind + 1 < argc)
        return mb_cli_usage_error(cmd, "unexpected argument '%s' (one file at a time)", argv[optind + 1]);
    const char *path = argv[optind];

    mb_error err = {{0}};
    mb_mesh mesh;
    mb_load_options lo = {.uv_set = uv_set, .warning = mb_cli_load_warning, .warning_user = (void *)cmd};
    mb_result r = mb_mesh_load(path, &lo, &mesh, &err);
    if (r != MB_OK)
        return mb_cli_fail(cmd, r, &err);
    mb_mesh_stats stats;
    r = mb_mesh_compute_stats(&mesh, &stats, &err);
    if (r != MB_OK) {
        mb_mesh_free(&mesh);
        return mb_cli_fail(cmd, r, &err);
    }
    /* The overlap estimate is a diagnostic: when it cannot be computed, say so and still report
     * everything else. */
    int have_overlap = 0;
    double overlap = 0.0;
    if (mesh.uvs) {
        mb_error oerr = {{0}};
        if (mb_raster_uv_overlap(&mesh, MB_INFO_OVERLAP_RES, &overlap, &oerr) == MB_OK)
            have_overlap = 1;
        else
            fprintf(stderr, "maskbake %s: warning: UV overlap not computed: %s\n", cmd, oerr.message);
    }

    const size_t flat_vertices = flat_shaded_vertices(path, &mesh, &lo);
    int code = 0;
    if (json) {
        json_t *o = info_json(path, &mesh, &stats, have_overlap, overlap, uv_set, flat_vertices);
        char *text = o ? json_dumps(o, JSON_INDENT(2)) : NULL;
        if (!text) {
            mb_error_set(&err, MB_ERR_NOMEM, "%s: out of memory formatting JSON", path);
            code = mb_cli_fail(cmd, MB_ERR_NOMEM, &err);
        } else {
            fputs(text, stdout);
            fputc('\n', stdout);
        }
        free(text);
        json_decref(o);
    } else {
        info_text(path, &mesh, &stats, have_overlap, overlap, uv_set, flat_vertices);
    }
    mb_mesh_free(&mesh);
    if (code == 0 && (fflush(stdout) != 0 || ferror(stdout))) {
        mb_error_set(&err, MB_ERR_OUTPUT, "cannot write to standard output");
        code = mb_cli_fail(cmd, MB_ERR_OUTPUT, &err);
    }
    return code;
}
