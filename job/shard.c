/* shard.c - partial results of sharded bakes and their merge (contract: maskbake/shard.h).
 *
 * The parts carry the caller's arguments, not a copy of every resolved setting: a front end's
 * merge parses them again with its own option table, so the outputs, their channel sources and
 * report.json come out of the same code as an unsharded bake's. The options hash covers the
 * caller's settings key and the resolved settings, so parts of different bakes are refused. */
#define _XOPEN_SOURCE 700
#include "maskbake/shard.h"

#include "maskbake/image.h"

#include <jansson.h>

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---------------------------------------------------------------- counts */

enum { K_U64, K_INT, K_DOUBLE };
/* A field of mb_bake_stats in the part's JSON; sum: merged parts add it up, else it is the
 * same in every part (resolved settings and whole-atlas counts) and taken from the first. */
static const struct {
    const char *name;
    size_t offset;
    int kind, sum;
} stat_fields[] = {
#define S(f, k, s) {#f, offsetof(mb_bake_stats, f), k, s}
    S(texels, K_U64, 0), S(covered_texels, K_U64, 1), S(miss_texels, K_U64, 1), S(overlap_texels, K_U64, 1),
    S(rays_projection, K_U64, 1), S(rays_ao, K_U64, 1), S(projection_samples, K_U64, 1),
    S(projection_hits, K_U64, 1), S(backface_hits, K_U64, 1), S(outside_in_disagreements, K_U64, 1), S(inside_out_triangles, K_U64, 0),
    S(uv_clipped_triangles, K_U64, 0),
    S(cage_vertices_not_enclosing, K_U64, 0), S(seconds_scene_build, K_DOUBLE, 1), S(seconds_bake, K_DOUBLE, 1),
    S(threads, K_INT, 0), S(seed, K_U64, 0), S(scene_built, K_INT, 0), S(width, K_INT, 0), S(height, K_INT, 0),
    S(samples, K_INT, 0), S(supersample, K_INT, 0), S(footprint_samples, K_INT, 0), S(padding, K_INT, 0), S(tile_size, K_INT, 0),
    S(sampler, K_INT, 0), S(ao_error, K_DOUBLE, 0), S(samples_min, K_INT, 0), S(samples_max, K_INT, 0),
    S(ao_distance, K_DOUBLE, 0), S(ray_front, K_DOUBLE, 0), S(ray_back, K_DOUBLE, 0), S(backface, K_INT, 0),
    S(projection, K_INT, 0), S(bvh, K_INT, 0), S(uv_wrap, K_INT, 0), S(signals, K_U64, 0),
    S(shard_index, K_INT, 0), S(shard_count, K_INT, 0), S(tiles_total, K_INT, 0), S(tiles_baked, K_INT, 1),
    S(rays_thickness, K_U64, 1), S(thickness_distance, K_DOUBLE, 0), S(height_min, K_DOUBLE, 0),
    S(height_max, K_DOUBLE, 0), S(position_min[0], K_DOUBLE, 0), S(position_min[1], K_DOUBLE, 0),
    S(position_min[2], K_DOUBLE, 0), S(position_max[0], K_DOUBLE, 0), S(position_max[1], K_DOUBLE, 0),
    S(position_max[2], K_DOUBLE, 0), S(id_source, K_INT, 0), S(id_count, K_INT, 0),
#undef S
};
#define STAT_FIELD_COUNT (sizeof stat_fields / sizeof stat_fields[0])

static double stat_get(const mb_bake_stats *st, size_t f, uint64_t *u)
{
    const char *p = (const char *)st + stat_fields[f].offset;
    switch (stat_fields[f].kind) {
    case K_U64:
        *u = *(const uint64_t *)p;
        return (double)*u;
    case K_INT: *u = (uint64_t)(int64_t) * (const int *)p; return *(const int *)p;
    default: *u = 0; return *(const double *)p;
    }
}

static void stat_set(mb_bake_stats *st, size_t f, uint64_t u, double d)
{
    char *p = (char *)st + stat_fields[f].offset;
    switch (stat_fields[f].kind) {
    case K_U64:
        *(uint64_t *)p = u;
        break;
    case K_INT: *(int *)p = (int)(int64_t)u; break;
    default: *(double *)p = d;
    }
}

/* Integers go as decimal strings: JSON numbers lose bits above 2^53 (seeds). */
static json_t *stats_json(const mb_bake_stats *st)
{
    json_t *o = json_object();
    for (size_t f = 0; f < STAT_FIELD_COUNT; ++f) {
        uint64_t u;
        double d = stat_get(st, f, &u);
        char text[32];
        snprintf(text, sizeof text, "%llu", (unsigned long long)u);
        if (stat_fields[f].kind == K_DOUBLE && !isfinite(d)) /* JSON has no infinity: --ao-distance 0 */
            snprintf(text, sizeof text, "%s", isnan(d) ? "nan" : d > 0 ? "inf" : "-inf");
        json_object_set_new(o, stat_fields[f].name,
                            stat_fields[f].kind == K_DOUBLE && isfinite(d) ? json_real(d) : json_string(text));
    }
    json_t *passes = json_array();
    for (int p = 0; p < st->pass_count; ++p)
        json_array_append_new(passes, json_pack("{s:s, s:I, s:I, s:f}", "name", st->passes[p].name, "rays",
                                                (json_int_t)st->passes[p].rays, "texels",
                                                (json_int_t)st->passes[p].texels, "seconds", st->passes[p].seconds));
    json_object_set_new(o, "passes", passes);
    return o;
}

/* Reads stats back; the pass names point into the JSON (kept alive by the parts). */
static int stats_read(const json_t *o, mb_bake_stats *st)
{
    memset(st, 0, sizeof *st);
    for (size_t f = 0; f < STAT_FIELD_COUNT; ++f) {
        const json_t *v = json_object_get(o, stat_fields[f].name);
        if (stat_fields[f].kind == K_DOUBLE) {
            const char *text = json_string_value(v);
            if (text && (!strcmp(text, "inf") || !strcmp(text, "-inf") || !strcmp(text, "nan")))
                stat_set(st, f, 0, text[0] == 'n' ? NAN : text[0] == '-' ? -INFINITY : INFINITY);
            else if (json_is_number(v))
                stat_set(st, f, 0, json_number_value(v));
            else
                return 0;
        } else {
            if (!json_is_string(v))
                return 0;
            stat_set(st, f, strtoull(json_string_value(v), NULL, 10), 0);
        }
    }
    const json_t *passes = json_object_get(o, "passes");
    if (!json_is_array(passes) || json_array_size(passes) > MB_MAX_PASSES)
        return 0;
    st->pass_count = (int)json_array_size(passes);
    for (int p = 0; p < st->pass_count; ++p) {
        const json_t *e = json_array_get(passes, (size_t)p);
        const json_t *name = json_object_get(e, "name");
        if (!json_is_string(name))
            return 0;
        st->passes[p].name = json_string_value(name);
        st->passes[p].rays = (uint64_t)json_integer_value(json_object_get(e, "rays"));
        st->passes[p].texels = (uint64_t)json_integer_value(json_object_get(e, "texels"));
        st->passes[p].seconds = json_number_value(json_object_get(e, "seconds"));
    }
    return 1;
}

/* ---------------------------------------------------------------- writing a part */

/* FNV-1a, 64 bits. */
static uint64_t fnv(uint64_t h, const char *s, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        h = (h ^ (unsigned char)s[i]) * 1099511628211ull;
    return h;
}

static void options_hash(const void *key, size_t key_size, const mb_bake_stats *st, char out[17])
{
    uint64_t h = fnv(14695981039346656037ull, key ? key : "", key ? key_size : 0);
    char text[512];
    int len = snprintf(text, sizeof text, "%d %d %d %d %d %d %d %d %.17g %d %d %.17g %.17g %.17g %d %d %d %llu %llu",
                       st->width, st->height, st->samples, st->supersample, st->footprint_samples, st->padding,
                       st->tile_size, (int)st->sampler,
                       st->ao_error, st->samples_min, st->samples_max, st->ao_distance, st->ray_front, st->ray_back,
                       (int)st->backface, (int)st->projection, (int)st->uv_wrap, (unsigned long long)st->signals, (unsigned long long)st->seed);
    h = fnv(h, text, (size_t)len);
    snprintf(out, 17, "%016llx", (unsigned long long)h);
}

typedef struct part_rows {
    int width, channels;
    const float *planes[MB_SIG_COUNT + 4 + MB_MAX_PASSES];
    const uint8_t *bytes[MB_SIG_COUNT + 4 + MB_MAX_PASSES];
} part_rows;

static void part_row(void *user, int y, float *row)
{
    const part_rows *p = user;
    const size_t base = (size_t)y * (size_t)p->width;
    for (int x = 0; x < p->width; ++x)
        for (int c = 0; c < p->channels; ++c)
            row[(size_t)x * (size_t)p->channels + (size_t)c] =
                p->planes[c] ? p->planes[c][base + (size_t)x] : (float)p->bytes[c][base + (size_t)x];
}

/* The staged path of the part's file of extension ext (added to set), into path. */
static mb_result part_name(mb_output_set *set, const mb_bake_stats *st, const char *ext, char *path, size_t n,
                           mb_error *err)
{
    char name[64];
    const char *staged = NULL;
    snprintf(name, sizeof name, "part-%d-of-%d.%s", st->shard_index, st->shard_count, ext);
    mb_result r = mb_output_set_add(set, name, 0, &staged, err);
    if (r == MB_OK && snprintf(path, n, "%s", staged) >= (int)n)
        r = mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", staged);
    return r;
}

mb_result mb_shard_write_part(const mb_shard_part_options *opts, const mb_bake_result *res,
                              const double lo[2][3], const double hi[2][3], mb_output_set *set, mb_error *err)
{
    const mb_bake_stats *st = &res->stats;
    const char *out_dir = opts->out_dir ? opts->out_dir : "";
    part_rows rows;
    memset(&rows, 0, sizeof rows);
    rows.width = res->width;
    const char *names[MB_SIG_COUNT + 4 + MB_MAX_PASSES];
    char valid_names[MB_MAX_PASSES][16];
    int c = 0;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if (res->signals[s])
            names[c] = mb_signal_name((mb_signal)s), rows.planes[c++] = res->signals[s];
    names[c] = "coverage", rows.bytes[c++] = res->coverage;
    names[c] = "miss", rows.bytes[c++] = res->miss;
    for (int g = 0; g < res->valid_count; ++g) {
        snprintf(valid_names[g], sizeof valid_names[g], "valid.%d", g);
        names[c] = valid_names[g], rows.bytes[c++] = res->valid[g];
    }
    if (res->ao_rays) {
        names[c] = "ao_rays", rows.planes[c++] = res->ao_rays;
        names[c] = "ao_error", rows.planes[c++] = res->ao_error;
    }
    rows.channels = c;
    char path[PATH_MAX + 32];
    mb_image_write_options wo = {MB_FORMAT_FLOAT, 1, 0, 0, 0};
    mb_result r = part_name(set, st, "exr", path, sizeof path, err);
    if (r == MB_OK)
        r = mb_image_write_named_rows(path, res->width, res->height, c, names, part_row, &rows, &wo, err);
    if (r != MB_OK)
        return r;

    json_t *args = json_array();
    for (int i = 0; i < opts->arg_count; ++i)
        json_array_append_new(args, json_string(opts->args[i]));
    char cwd[PATH_MAX], hash[17];
    if (!getcwd(cwd, sizeof cwd))
        cwd[0] = 0;
    options_hash(opts->settings_key, opts->settings_key_size, st, hash);
    json_t *groups = json_array();
    for (int g = 0; g < res->valid_count; ++g)
        json_array_append_new(groups, json_integer((json_int_t)res->valid_signals[g]));
    json_t *bounds = json_array();
    for (int m = 0; m < 2; ++m)
        json_array_append_new(bounds, json_pack("[ffffff]", lo[m][0], lo[m][1], lo[m][2], hi[m][0], hi[m][1], hi[m][2]));
    /* The plane file's own hash, so merge can tell it from another part's (a copy, or a shard
     * stopped between the image's rename and this file's). */
    uint64_t exr_hash = 0;
    if ((r = mb_file_hash(path, NULL, &exr_hash, err)) != MB_OK) {
        json_decref(args), json_decref(groups), json_decref(bounds);
        return r;
    }
    char exr_hex[17];
    snprintf(exr_hex, sizeof exr_hex, "%016llx", (unsigned long long)exr_hash);
    const char *exr_name = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    json_t *doc = json_pack("{s:i, s:i, s:s, s:o, s:s, s:o, s:o, s:o, s:O, s:s, s:s}", "shard", st->shard_index,
                            "shards", st->shard_count, "options_hash", hash, "args", args, "cwd", cwd, "valid_groups",
                            groups, "bounds", bounds, "counts", stats_json(st), "identity", (json_t *)opts->identity,
                            "exr", exr_name, "exr_xxh3", exr_hex);
    if ((r = part_name(set, st, "json", path, sizeof path, err)) != MB_OK || !doc) {
        json_decref(doc);
        return r != MB_OK ? r : mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot build the part's description", path);
    }
    /* Both files are staged in set and move into place together with its commit. */
    FILE *f = fopen(path, "wx"); /* inside the set's private staging folder */
    int bad = !f || json_dumpf(doc, f, JSON_INDENT(2) | JSON_SORT_KEYS) != 0;
    bad |= f && fclose(f) != 0;
    json_decref(doc);
    if (bad)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s/part-%d-of-%d.json: cannot write", out_dir, st->shard_index,
                            st->shard_count);
    return MB_OK;
}

/* ---------------------------------------------------------------- reading and merging */

struct mb_shard_parts {
    int count;                   /* N */
    json_t **docs;               /* docs[K - 1]: the part's JSON */
    char **exr;                  /* exr[K - 1]: its image */
    double lo[2][3], hi[2][3];   /* the meshes' bounds (the miss check's message) */
    mb_identity identity;        /* the identity every part was baked under */
    const char **args;           /* the first part's recorded arguments, arg_count of them */
    int arg_count;
};

void mb_shard_parts_free(mb_shard_parts *parts)
{
    if (!parts)
        return;
    for (int k = 0; k < parts->count; ++k) {
        json_decref(parts->docs ? parts->docs[k] : NULL);
        free(parts->exr ? parts->exr[k] : NULL);
    }
    free(parts->docs);
    free(parts->exr);
    free(parts->args);
    mb_identity_free(&parts->identity);
    free(parts);
}

/* path with its extension (.json or .exr) replaced by ext. */
static char *with_ext(const char *path, const char *ext)
{
    const char *dot = strrchr(path, '.');
    size_t stem = dot && !strchr(dot, '/') ? (size_t)(dot - path) : strlen(path);
    char *out = malloc(stem + strlen(ext) + 1);
    if (out)
        memcpy(out, path, stem), strcpy(out + stem, ext);
    return out;
}

/* Whether name is "part-K-of-N.json". */
static int is_part_name(const char *name)
{
    int k, n, end = 0;
    return sscanf(name, "part-%d-of-%d.json%n", &k, &n, &end) == 2 && end > 0 && name[end] == 0;
}

static int compare_names(const void *x, const void *y)
{
    return strcmp(*(char *const *)x, *(char *const *)y);
}

/* The parts paths name: a part's .json or .exr as it is, a folder as every part-K-of-N.json
 * in it (a farm gives each shard its own output folder). *out holds count + found strings the
 * caller frees one by one; a folder without a part is MB_ERR_INPUT. */
static mb_result expand_paths(const char *const *paths, int count, char ***out, int *out_count, mb_error *err)
{
    size_t cap = (size_t)count + 8, n = 0;
    char **list = calloc(cap, sizeof *list);
    mb_result r = list ? MB_OK : mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the parts");
    for (int i = 0; i < count && r == MB_OK; ++i) {
        struct stat st;
        if (stat(paths[i], &st) != 0 || !S_ISDIR(st.st_mode)) {
            if (!(list[n++] = strdup(paths[i])))
                r = mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the parts");
            if (n == cap && r == MB_OK) {
                char **grown = realloc(list, 2 * cap * sizeof *list);
                if (!grown)
                    r = mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the parts");
                else
                    list = grown, cap *= 2;
            }
            continue;
        }
        DIR *dir = opendir(paths[i]);
        if (!dir) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: cannot list: %s", paths[i], strerror(errno));
            break;
        }
        const size_t first = n;
        struct dirent *e;
        while (r == MB_OK && (e = readdir(dir))) {
            if (!is_part_name(e->d_name))
                continue;
            size_t len = strlen(paths[i]) + strlen(e->d_name) + 2;
            if (!(list[n] = malloc(len))) {
                r = mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the parts");
                break;
            }
            snprintf(list[n++], len, "%s/%s", paths[i], e->d_name);
            if (n == cap) {
                char **grown = realloc(list, 2 * cap * sizeof *list);
                if (!grown)
                    r = mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the parts");
                else
                    list = grown, cap *= 2;
            }
        }
        closedir(dir);
        if (r == MB_OK && n == first)
            r = mb_error_set(err, MB_ERR_INPUT, "%s: a folder without a part (no part-K-of-N.json in it)", paths[i]);
        qsort(list + first, n - first, sizeof *list, compare_names);
    }
    *out = list;
    *out_count = (int)n;
    return r;
}

/* The part's identity (the stamp the shard took before it baked) into *id. */
static mb_result part_identity(const json_t *doc, const char *json_path, mb_identity *id, mb_error *err)
{
    const json_t *o = json_object_get(doc, "identity");
    mb_result r = o ? mb_stamp_identity_read(o, id, err)
                    : mb_error_set(err, MB_ERR_INPUT, "no identity (a part of an older maskbake: bake the shard again)");
    if (r != MB_OK) {
        char why[sizeof err->message];
        snprintf(why, sizeof why, "%s", err->message);
        mb_error_set(err, r, "%s: %s", json_path, why);
    }
    return r;
}

/* The part's image is the one its JSON names: the same XXH3-64 as when the shard wrote it. */
static mb_result check_part_image(const json_t *doc, const char *json_path, const char *exr, mb_error *err)
{
    const char *want = json_string_value(json_object_get(doc, "exr_xxh3"));
    uint64_t hash = 0;
    mb_result r = mb_file_hash(exr, NULL, &hash, err);
    if (r != MB_OK)
        return r;
    char have[17];
    snprintf(have, sizeof have, "%016llx", (unsigned long long)hash);
    if (!want || strcmp(want, have))
        return mb_error_set(err, MB_ERR_INPUT,
                            "%s: not the image %s names (xxh3 %s, the part says %s): a copy of another part's, "
                            "or a shard stopped while it wrote; bake that shard again",
                            exr, json_path, have, want ? want : "nothing");
    return MB_OK;
}

/* The first part's recorded arguments into parts->args. */
static mb_result read_args(mb_shard_parts *parts, mb_error *err)
{
    const json_t *a = json_object_get(parts->docs[0], "args");
    const size_t n = json_array_size(a);
    if (!(parts->args = calloc(n + 1, sizeof *parts->args)))
        return mb_error_set(err, MB_ERR_NOMEM, "merge: out of memory");
    for (size_t i = 0; i < n; ++i) {
        const char *arg = json_string_value(json_array_get(a, i));
        if (arg)
            parts->args[parts->arg_count++] = arg;
    }
    return MB_OK;
}

mb_result mb_shard_parts_open(const char *const *given, int given_count, mb_shard_parts **out, mb_error *err)
{
    *out = NULL;
    mb_shard_parts *parts = calloc(1, sizeof *parts);
    if (!parts)
        return mb_error_set(err, MB_ERR_NOMEM, "merge: out of memory");
    char **paths = NULL;
    int count = 0;
    mb_result r = expand_paths(given, given_count, &paths, &count, err);
    const char *first_hash = NULL;
    char *first_path = NULL;
    for (int i = 0; i < count && r == MB_OK; ++i) {
        char *json_path = with_ext(paths[i], ".json");
        json_error_t je;
        json_t *doc = json_path ? json_load_file(json_path, 0, &je) : NULL;
        json_int_t k = 0, n = 0;
        const char *hash = NULL;
        mb_identity id = {0};
        if (!doc)
            r = mb_error_set(err, MB_ERR_INPUT, "%s: not a readable part: %s", json_path ? json_path : paths[i],
                             json_path ? je.text : "out of memory");
        else if (json_unpack(doc, "{s:I, s:I, s:s}", "shard", &k, "shards", &n, "options_hash", &hash) || n < 1 ||
                 k < 1 || k > n)
            r = mb_error_set(err, MB_ERR_INPUT, "%s: not a part of a sharded bake (no shard, shards, options_hash)",
                             json_path);
        else if (parts->count && n != parts->count)
            r = mb_error_set(err, MB_ERR_INPUT, "%s: part of %lld shards, but %s is of %d", json_path, (long long)n,
                             first_path, parts->count);
        else if (first_hash && strcmp(hash, first_hash))
            r = mb_error_set(err, MB_ERR_INPUT, "%s: baked with other options than %s (options hash %s, not %s)",
                             json_path, first_path, hash, first_hash);
        else if ((r = part_identity(doc, json_path, &id, err)) == MB_OK && parts->count) {
            char why[900];
            if (mb_identity_difference(&parts->identity, &id, why, sizeof why))
                r = mb_error_set(err, MB_ERR_INPUT, "%s: baked from other inputs than %s: %s", json_path, first_path,
                                 why);
        }
        if (r == MB_OK && !parts->count) {
            parts->count = (int)n;
            parts->docs = calloc((size_t)n, sizeof *parts->docs);
            parts->exr = calloc((size_t)n, sizeof *parts->exr);
            parts->identity = id;
            memset(&id, 0, sizeof id);
            if (!parts->docs || !parts->exr)
                r = mb_error_set(err, MB_ERR_NOMEM, "merge: out of memory");
        }
        mb_identity_free(&id);
        if (r == MB_OK && parts->docs[k - 1])
            r = mb_error_set(err, MB_ERR_INPUT, "%s: shard %lld of %lld is given twice", json_path, (long long)k,
                             (long long)n);
        if (r == MB_OK && !(parts->exr[k - 1] = with_ext(paths[i], ".exr")))
            r = mb_error_set(err, MB_ERR_NOMEM, "merge: out of memory");
        if (r == MB_OK && (r = check_part_image(doc, json_path, parts->exr[k - 1], err)) == MB_OK) {
            parts->docs[k - 1] = doc;
            if (!first_hash)
                first_hash = hash, first_path = json_path, json_path = NULL;
            doc = NULL;
        }
        json_decref(doc);
        free(json_path);
    }
    for (int k = 0; r == MB_OK && k < parts->count; ++k)
        if (!parts->docs[k])
            r = mb_error_set(err, MB_ERR_INPUT, "%s: shard %d of %d is missing among the parts given", first_path,
                             k + 1, parts->count);
    const json_t *bounds = r == MB_OK ? json_object_get(parts->docs[0], "bounds") : NULL;
    for (int m = 0; bounds && m < 2; ++m)
        for (int j = 0; j < 6; ++j) {
            double v = json_number_value(json_array_get(json_array_get(bounds, (size_t)m), (size_t)j));
            if (j < 3)
                parts->lo[m][j] = v;
            else
                parts->hi[m][j - 3] = v;
        }
    if (r == MB_OK)
        r = read_args(parts, err);
    free(first_path);
    for (int i = 0; i < count; ++i)
        free(paths[i]);
    free(paths);
    if (r != MB_OK)
        mb_shard_parts_free(parts);
    else
        *out = parts;
    return r;
}

mb_result mb_shard_parts_check_inputs(const mb_shard_parts *parts, const json_t *identity, mb_error *err)
{
    mb_identity now;
    mb_result r = mb_stamp_identity_read(identity, &now, err);
    if (r != MB_OK)
        return r;
    char why[900];
    if (mb_identity_difference(&parts->identity, &now, why, sizeof why))
        r = mb_error_set(err, MB_ERR_INPUT, "the inputs changed since the shards read them: %s; bake the shards again",
                         why);
    mb_identity_free(&now);
    return r;
}

const char *const *mb_shard_parts_args(const mb_shard_parts *parts, int *count, const char **cwd)
{
    *count = parts->arg_count;
    if (cwd) {
        const char *dir = json_string_value(json_object_get(parts->docs[0], "cwd"));
        *cwd = dir ? dir : "";
    }
    return parts->args;
}

/* Reads one part's image into a result of its own shape. */
static mb_result read_part(const char *exr, const json_t *doc, mb_bake_result *part, mb_error *err)
{
    memset(part, 0, sizeof *part);
    if (!stats_read(json_object_get(doc, "counts"), &part->stats))
        return mb_error_set(err, MB_ERR_INPUT, "%s: the part's counts are incomplete", exr);
    const mb_bake_stats *st = &part->stats;
    char names[MB_SIG_COUNT + 4 + MB_MAX_PASSES][64];
    int count = 0;
    mb_image img = {0};
    mb_result r = mb_image_channel_names(exr, names, (int)(sizeof names / sizeof names[0]), &count, err);
    if (r == MB_OK)
        r = mb_image_read(exr, &img, err);
    if (r != MB_OK)
        return r;
    if (img.width != st->width || img.height != st->height) {
        free(img.pixels);
        return mb_error_set(err, MB_ERR_INPUT, "%s: %dx%d, but the part says %dx%d", exr, img.width, img.height,
                            st->width, st->height);
    }
    const size_t texels = (size_t)img.width * (size_t)img.height;
    part->width = img.width, part->height = img.height;
    const json_t *groups = json_object_get(doc, "valid_groups");
    part->valid_count = (int)json_array_size(groups);
    if (part->valid_count > MB_MAX_PASSES)
        part->valid_count = 0;
    for (int g = 0; g < part->valid_count; ++g)
        part->valid_signals[g] = (mb_signal_set)json_integer_value(json_array_get(groups, (size_t)g));
    int ok = 1;
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        if (st->signals & MB_SIGNAL_BIT(s))
            ok &= (part->signals[s] = malloc(texels * sizeof(float))) != NULL;
    ok &= (part->coverage = malloc(texels)) != NULL && (part->miss = malloc(texels)) != NULL;
    for (int g = 0; g < part->valid_count; ++g)
        ok &= (part->valid[g] = malloc(texels)) != NULL;
    int found = 0;
    for (int c = 0; ok && c < count; ++c) {
        float *plane = NULL;
        uint8_t *bytes = NULL;
        mb_signal s = mb_signal_from_name(names[c]);
        int g = -1;
        if (s < MB_SIG_COUNT)
            plane = part->signals[s];
        else if (!strcmp(names[c], "coverage"))
            bytes = part->coverage;
        else if (!strcmp(names[c], "miss"))
            bytes = part->miss;
        else if (sscanf(names[c], "valid.%d", &g) == 1 && g >= 0 && g < part->valid_count)
            bytes = part->valid[g];
        else if (!strcmp(names[c], "ao_rays") || !strcmp(names[c], "ao_error")) {
            float **dst = names[c][3] == 'r' ? &part->ao_rays : &part->ao_error;
            ok &= (*dst = malloc(texels * sizeof(float))) != NULL;
            plane = *dst;
        }
        if (!plane && !bytes)
            continue;
        ++found;
        for (size_t i = 0; ok && i < texels; ++i) {
            float v = img.pixels[i * (size_t)img.channels + (size_t)c];
            if (plane)
                plane[i] = v;
            else
                bytes[i] = (uint8_t)(v != 0);
        }
    }
    free(img.pixels);
    int want = 2 + part->valid_count + (int)(!!part->ao_rays + !!part->ao_error);
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        want += (st->signals & MB_SIGNAL_BIT(s)) != 0;
    if (!ok)
        r = mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory for its planes", exr);
    else if (found != want)
        r = mb_error_set(err, MB_ERR_INPUT, "%s: %d of the %d planes the part names are in the image", exr, found,
                         want);
    if (r != MB_OK)
        mb_bake_result_free(part);
    return r;
}

mb_result mb_shard_parts_merge(const mb_shard_parts *parts, mb_progress_fn progress, void *user,
                               mb_bake_result *res, mb_error *err)
{
    memset(res, 0, sizeof *res);
    mb_result r = MB_OK;
    for (int k = 0; k < parts->count && r == MB_OK; ++k) {
        mb_bake_result part;
        if ((r = read_part(parts->exr[k], parts->docs[k], &part, err)) != MB_OK)
            break;
        if (k == 0)
            r = mb_bake_shard_init(res, &part, err);
        if (r == MB_OK && (part.stats.shard_index != k + 1 || part.stats.pass_count != res->stats.pass_count))
            r = mb_error_set(err, MB_ERR_INPUT, "%s: its counts do not belong to shard %d", parts->exr[k], k + 1);
        if (r == MB_OK && (r = mb_bake_shard_merge(res, &part, err)) != MB_OK) {
            char why[sizeof err->message];
            snprintf(why, sizeof why, "%s", err->message);
            mb_error_set(err, MB_ERR_INPUT, "%s: %s", parts->exr[k], why);
        }
        for (size_t f = 0; r == MB_OK && k > 0 && f < STAT_FIELD_COUNT; ++f)
            if (stat_fields[f].sum) {
                uint64_t a, b;
                double da = stat_get(&res->stats, f, &a), db = stat_get(&part.stats, f, &b);
                stat_set(&res->stats, f, a + b, da + db);
            }
        for (int p = 0; r == MB_OK && k > 0 && p < part.stats.pass_count; ++p) {
            res->stats.passes[p].rays += part.stats.passes[p].rays;
            res->stats.passes[p].texels += part.stats.passes[p].texels;
            res->stats.passes[p].seconds += part.stats.passes[p].seconds;
        }
        mb_bake_result_free(&part);
    }
    if (r == MB_OK) {
        res->stats.shard_index = res->stats.shard_count = 0; /* the whole */
        r = mb_bake_pad(res, progress, user, err);
    }
    for (int g = 0; g < res->valid_count; ++g)
        free(res->valid[g]), res->valid[g] = NULL;
    res->valid_count = 0;
    if (r != MB_OK)
        mb_bake_result_free(res);
    return r;
}

static mb_result job_check(void *user, const json_t *identity, mb_error *err)
{
    return mb_shard_parts_check_inputs(user, identity, err);
}

static mb_result job_merge(void *user, mb_progress_fn progress, void *progress_user, mb_bake_result *res,
                           mb_error *err)
{
    return mb_shard_parts_merge(user, progress, progress_user, res, err);
}

void mb_shard_parts_job(const mb_shard_parts *parts, mb_job_parts *out)
{
    memset(out, 0, sizeof *out);
    out->check = job_check;
    out->merge = job_merge;
    out->user = (void *)parts;
    memcpy(out->lo, parts->lo, sizeof out->lo);
    memcpy(out->hi, parts->hi, sizeof out->hi);
}
