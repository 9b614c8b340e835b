/* job_run.c - a whole bake into a folder (maskbake/job.h): the texture sets and their files,
 * the output guard, the load, the bake of every set (or a grouped bake, or a sharded bake's
 * parts), the miss policy and its warnings, the images, EXR masks, glTF, report.json, preview,
 * report.html and stamp staged in one output set, and its one commit. */
#define _XOPEN_SOURCE 700
#include "job/job_internal.h"

#include "maskbake/image.h"
#include "maskbake/preview.h"
#include "maskbake/report.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---------------------------------------------------------------- files */

/* The files of a run besides its images. Each texture set has its own EXR masks; the model
 * and the report are the run's. */
enum { FILE_COVERAGE_EXR, FILE_MISS_EXR, FILE_AO_RAYS_EXR, FILE_AO_ERROR_EXR, FILE_MODEL, FILE_MODEL_BIN,
       FILE_PREVIEW, FILE_REPORT_HTML, FILE_REPORT, FILE_FIXED };
#define FILE_SET_FIXED FILE_MODEL /* the fixed files before it are per texture set */

/* One set of maps: the whole selection, or the triangles of one material (--per-material), of one
 * UDIM tile (--udim) or both, whose files carry the set's stem (mask.png -> mask_<stem>.png,
 * mask.1001.png, mask_<stem>.1001.png). */
typedef struct texture_set {
    long material;                /* index into the low poly's materials, or -1 for every material */
    int udim;                     /* its UDIM tile (maskbake.h, bake/udim.c), or 0 for every tile */
    char stem[JOB_NAME_MAX + 24 + MB_UDIM_NAME_MAX]; /* "" or "_" + the material's safe file stem,
                                                       then the tile's --udim-name (".1001") */
    size_t material_stem;         /* the length of the material's part of stem */
} texture_set;

/* Whether triangle t of low belongs to texture set s. */
static int set_holds(const texture_set *s, const mb_mesh *low, size_t t)
{
    return (s->material < 0 || low->triangle_materials[t] == (uint32_t)s->material) &&
           (!s->udim || mb_udim_of_triangle(low, t) == s->udim);
}

/* Every file a run may write, in the order they are moved into place: per texture set its
 * images then its EXRs, then the model, its buffer and report.json last. */
typedef struct run_files {
    int set_count;
    texture_set *sets;            /* set_count entries (owned) */
    int output_count;             /* images per set (the outputs of the settings) */
    int wanted[FILE_FIXED];       /* images are always wanted */
    int total;                    /* entries of path, name, staged */
    char **path;                  /* final paths (owned) */
    char **name;                  /* their file names: the glTF's URIs and messages */
    char **staged;                /* the same inside the staging folder, while one exists */
    const char **all;             /* every wanted final path, in order */
    int count;                    /* of all */
} run_files;

/* Index of image slot (< output_count) or of fixed file output_count + FILE_* of a set; the
 * run's own files (model, buffer, report) ignore the set. */
static int file_index(const run_files *f, int set, int slot)
{
    const int per_set = f->output_count + FILE_SET_FIXED;
    if (slot >= f->output_count + FILE_SET_FIXED)
        return f->set_count * per_set + slot - f->output_count - FILE_SET_FIXED;
    return set * per_set + slot;
}

static int file_wanted(const run_files *f, int index)
{
    const int per_set = f->output_count + FILE_SET_FIXED;
    const int slot = index < f->set_count * per_set ? index % per_set : f->output_count + FILE_SET_FIXED +
                                                                            (index - f->set_count * per_set);
    return slot < f->output_count || f->wanted[slot - f->output_count];
}

/* The final path of the run's own file id (id >= FILE_SET_FIXED). */
static const char *run_file(const run_files *f, int id)
{
    return f->path[file_index(f, 0, f->output_count + id)];
}

static void free_files(run_files *f)
{
    for (int i = 0; i < f->total; ++i) {
        free(f->path ? f->path[i] : NULL);
        free(f->name ? f->name[i] : NULL);
        free(f->staged ? f->staged[i] : NULL);
    }
    free(f->path);
    free(f->name);
    free(f->staged);
    free(f->all);
    free(f->sets);
    memset(f, 0, sizeof *f);
}

/* "dir/name" into a new string, with stem inserted before name's extension. */
static char *stemmed_path(const char *dir, const char *name, const char *stem)
{
    const char *dot = strrchr(name, '.');
    const size_t base = dot && dot != name ? (size_t)(dot - name) : strlen(name);
    const size_t len = (dir ? strlen(dir) + 1 : 0) + strlen(name) + strlen(stem) + 1;
    char *p = malloc(len);
    if (p)
        snprintf(p, len, "%s%s%.*s%s%s", dir ? dir : "", dir ? "/" : "", (int)base, name, stem, name + base);
    return p;
}

/* Plans every file of the run from the settings and the texture sets (ownership of sets moves
 * to f). Two files of one name are a usage error. */
static mb_result plan_files(const mb_job_options *a, texture_set *sets, int set_count, run_files *f, mb_error *err)
{
    static const char *const names[FILE_FIXED] = {"coverage.exr", "miss.exr", "ao_rays.exr", "ao_error.exr",
                                                  "model.gltf", "model.bin", "preview.png", "report.html",
                                                  "report.json"};
    memset(f, 0, sizeof *f);
    f->sets = sets;
    f->set_count = set_count;
    f->output_count = a->output_count;
    f->wanted[FILE_COVERAGE_EXR] = f->wanted[FILE_MISS_EXR] = a->channels_exr;
    /* The adaptive AO's planes exist when the AO signal is baked (no constant AO). */
    f->wanted[FILE_AO_RAYS_EXR] = f->wanted[FILE_AO_ERROR_EXR] =
        a->channels_exr && (a->bake.signals & MB_SIGNAL_BIT(MB_SIG_AO)) && a->bake.ao_error > 0;
    f->wanted[FILE_MODEL] = a->gltf;
    f->wanted[FILE_MODEL_BIN] = a->gltf && !a->glb;
    f->wanted[FILE_PREVIEW] = a->preview || a->report_html; /* the page shows the sheet */
    f->wanted[FILE_REPORT_HTML] = a->report_html;
    f->wanted[FILE_REPORT] = 1;
    f->total = set_count * (a->output_count + FILE_SET_FIXED) + FILE_FIXED - FILE_SET_FIXED;
    f->path = calloc((size_t)f->total, sizeof *f->path);
    f->name = calloc((size_t)f->total, sizeof *f->name);
    f->staged = calloc((size_t)f->total, sizeof *f->staged);
    f->all = calloc((size_t)f->total, sizeof *f->all);
    if (!f->path || !f->name || !f->staged || !f->all)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory planning the outputs");
    for (int k = 0; k < set_count; ++k)
        for (int slot = 0; slot < a->output_count + FILE_FIXED; ++slot) {
            if (slot >= a->output_count + FILE_SET_FIXED && k > 0)
                continue;
            const int i = file_index(f, k, slot);
            const char *name = slot < a->output_count ? a->outputs[slot].name : names[slot - a->output_count];
            if (slot == a->output_count + FILE_MODEL && a->glb)
                name = "model.glb";
            const char *stem = slot < a->output_count + FILE_SET_FIXED ? sets[k].stem : "";
            if (!(f->path[i] = stemmed_path(a->out.path, name, stem)) || !(f->name[i] = stemmed_path(NULL, name, stem)))
                return mb_error_set(err, MB_ERR_NOMEM, "out of memory planning the outputs");
            if (strlen(f->path[i]) >= PATH_MAX)
                return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", f->path[i]);
        }
    for (int i = 0; i < f->total; ++i) {
        if (!file_wanted(f, i))
            continue;
        for (int j = 0; j < f->count; ++j)
            if (!strcmp(f->all[j], f->path[i]))
                return mb_error_set(err, MB_ERR_USAGE, "%s: two outputs are named like that", f->path[i]);
        f->all[f->count++] = f->path[i];
    }
    return MB_OK;
}

/* A material's name as a file stem: ASCII letters, digits, '-', '_' and '.' kept, anything else
 * (spaces, slashes, bytes of other scripts) '_', no leading '.', at most 64 bytes; "material"
 * when nothing is left. */
static void safe_stem(const char *name, char *out, size_t size)
{
    size_t n = 0;
    for (const char *p = name; *p && n + 1 < size && n < 64; ++p) {
        const unsigned char c = (unsigned char)*p;
        const int keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                         c == '_' || (c == '.' && n > 0);
        out[n++] = keep ? (char)c : '_';
    }
    out[n] = 0;
    if (!n)
        snprintf(out, size, "material");
}

/* Whether a set's material stem (its stem without the tile's part) is stem. */
static int stem_taken(const texture_set *sets, int count, const char *stem)
{
    for (int k = 0; k < count; ++k) {
        const size_t len = sets[k].material_stem;
        if (strlen(stem) == len && !strncasecmp(sets[k].stem, stem, len))
            return 1;
    }
    return 0;
}

/* The texture sets of a bake: one for the whole selection; with --per-material one for every
 * material of low that has triangles, in material order, each with a unique stem (materials
 * whose safe names are alike, case ignored as some file systems compare, get "_INDEX" appended,
 * again until unique); with --udim each of those split into the UDIM tiles its triangles use,
 * in tile order (stem + ".TILE"). low may be NULL when neither is asked. The materials without
 * triangles are listed in skipped ("" when none); a UV outside the tiles is MB_ERR_INPUT. */
static mb_result plan_sets(const mb_job_options *a, const mb_mesh *low, texture_set **out, int *count, char *skipped,
                           size_t skipped_size, mb_error *err)
{
    *out = NULL;
    *count = 0;
    skipped[0] = 0;
    if (a->per_material && (!low->triangle_materials || !low->material_count))
        return mb_error_set(err, MB_ERR_INPUT, "%s: has no materials, so " OPT("per_material") " has nothing to split",
                            a->low.path);
    const size_t groups = a->per_material ? low->material_count : 1; /* the sets before the tiles */
    const size_t tiles = a->udim ? MB_UDIM_COUNT : 1;
    size_t *used = calloc(groups, sizeof *used);
    char (*base)[JOB_NAME_MAX] = calloc(groups, sizeof *base);
    unsigned char *tile_used = calloc(groups * tiles, 1);
    texture_set *sets = calloc(groups * tiles, sizeof *sets);
    mb_result r = used && base && tile_used && sets ? MB_OK : mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory",
                                                                           a->low.path);
    if (r == MB_OK && a->udim)
        r = mb_udim_tiles_used(low, a->low.path, a->per_material, tile_used, err);
    int n = 0;
    size_t said = 0;
    for (size_t t = 0; r == MB_OK && a->per_material && t < low->triangle_count; ++t)
        ++used[low->triangle_materials[t]];
    for (size_t m = 0; r == MB_OK && a->per_material && m < groups; ++m)
        safe_stem(low->materials[m].name, base[m], sizeof base[m]);
    for (size_t m = 0; r == MB_OK && m < groups; ++m) {
        char stem[JOB_NAME_MAX + 24] = "";
        if (a->per_material) {
            if (!used[m]) {
                if (said + 16 < skipped_size)
                    said += (size_t)snprintf(skipped + said, skipped_size - said, "%s%zu '%s'", said ? ", " : "", m,
                                             low->materials[m].name);
                continue;
            }
            int alike = 0;
            for (size_t o = 0; o < groups; ++o)
                alike |= o != m && used[o] && !strcasecmp(base[o], base[m]);
            snprintf(stem, sizeof stem, "_%s", base[m]);
            for (int tries = alike; (tries || stem_taken(sets, n, stem)) && strlen(stem) + 24 < sizeof stem;
                 tries = 0) {
                size_t len = strlen(stem);
                snprintf(stem + len, sizeof stem - len, "_%zu", m);
            }
        }
        for (size_t i = 0; i < tiles; ++i) {
            if (a->udim && !tile_used[m * tiles + i])
                continue;
            char tile[MB_UDIM_NAME_MAX] = "", why[200];
            sets[n].material = a->per_material ? (long)m : -1;
            sets[n].udim = a->udim ? MB_UDIM_FIRST + (int)i : 0;
            if (a->udim && !mb_udim_name(a->udim_name, sets[n].udim, tile, sizeof tile, why, sizeof why)) {
                r = mb_error_set(err, MB_ERR_USAGE, OPT("udim_name") ": %s", why); /* checked when parsed */
                break;
            }
            snprintf(sets[n].stem, sizeof sets[n].stem, "%s%s", stem, tile);
            sets[n].material_stem = strlen(stem);
            ++n;
        }
    }
    free(used);
    free(base);
    free(tile_used);
    if (r != MB_OK) {
        free(sets);
        return r;
    }
    *out = sets;
    *count = n;
    return MB_OK;
}

/* remove_created_dirs undoes what it made. */
mb_result mb_job_out_dir_create(const char *dir, size_t *created, mb_error *err)
{
    if (created)
        *created = 0;
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s", dir) >= (int)sizeof path)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", dir);
    struct stat st;
    /* Each prefix ending before a '/' (and the whole path), shortest first; "/" itself and
     * repeated slashes are skipped. */
    for (char *p = path + 1;; ++p) {
        if (*p != '/' && *p != 0)
            continue;
        char saved = *p;
        *p = 0;
        if (p[-1] != '/' && mkdir(path, 0777) == 0) {
            if (created && !*created)
                *created = (size_t)(p - path);
        } else if (p[-1] != '/' && errno != EEXIST) {
            int e = errno;
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create the output directory %s: %s", dir,
                                path, strerror(e));
        }
        if (p[-1] != '/' && (stat(path, &st) != 0 || !S_ISDIR(st.st_mode)))
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: %s is not a directory", dir, path);
        *p = saved;
        if (!saved)
            break;
    }
    if (access(dir, W_OK | X_OK) != 0)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: output directory not writable: %s", dir, strerror(errno));
    return MB_OK;
}

/* Removes the folders mb_job_out_dir_create created for DIR (created: its *created), deepest first,
 * each only while empty: a failed bake leaves no folder of its own making behind. */
static void remove_created_dirs(const char *dir, size_t created)
{
    char path[PATH_MAX];
    if (!created || snprintf(path, sizeof path, "%s", dir) >= (int)sizeof path)
        return;
    size_t len = strlen(path);
    while (len > created && path[len - 1] == '/') /* "out/" names the folder "out" */
        path[--len] = 0;
    while (len >= created) {
        if (rmdir(path) != 0)
            return;
        while (len > 0 && path[len - 1] != '/')
            --len;
        while (len > 0 && path[len - 1] == '/')
            --len;
        path[len] = 0;
    }
}

/* Refuses outputs over the inputs (meshes and source images) or the files they reference, and
 * (without --force) over files no previous bake wrote: the rules of the output guard (maskbake/output.h). */
static mb_result check_overwrite(const mb_job_options *a, const run_files *f, mb_file_digests *digests, mb_error *err)
{
    const mb_source_expr *used[MB_CH_COUNT + 4 * JOB_MAX_OUTPUTS];
    int count = 0;
    size_t images = 0;
    for (int c = 0; c < MB_CH_COUNT; ++c)
        used[count++] = &a->channels->source[c];
    for (int o = 0; o < a->output_count; ++o)
        for (int s = 0; s < 4; ++s)
            used[count++] = &a->outputs[o].overrides[s];
    for (int i = 0; i < count; ++i)
        images += (size_t)used[i]->image_count;
    const char **inputs = malloc((3 + images) * sizeof *inputs);
    if (!inputs)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the inputs");
    size_t n = 0;
    inputs[n++] = a->low.path;
    inputs[n++] = a->high.path;
    inputs[n++] = a->cage.path;
    for (int i = 0; i < count; ++i)
        for (int k = 0; k < used[i]->image_count; ++k)
            inputs[n++] = used[i]->images[k].path;
    /* A sheet or page that maskbake preview / maskbake report drew after the bake is newer than
     * report.json, yet maskbake's own: its tag lets it be replaced. */
    const char *looks[2];
    int looks_force[2], look_count = 0;
    if (f->wanted[FILE_PREVIEW]) {
        looks_force[look_count] = mb_image_is_preview_sheet(run_file(f, FILE_PREVIEW));
        looks[look_count++] = run_file(f, FILE_PREVIEW);
    }
    if (f->wanted[FILE_REPORT_HTML]) {
        looks_force[look_count] = mb_html_is_maskbake_page(run_file(f, FILE_REPORT_HTML));
        looks[look_count++] = run_file(f, FILE_REPORT_HTML);
    }
    const char **others = malloc((size_t)f->count * sizeof *others);
    size_t other_count = 0;
    for (int i = 0; others && i < f->count; ++i)
        if (f->all[i] != run_file(f, FILE_PREVIEW) && f->all[i] != run_file(f, FILE_REPORT_HTML))
            others[other_count++] = f->all[i];
    /* Rule 1 for every file in one pass over the inputs (a sculpt's OBJ is read once), then
     * rule 2 with each file's own force. */
    mb_result r = others ? mb_output_guard_check(inputs, n, f->all, (size_t)f->count, 1, NULL, digests, err)
                         : mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the outputs");
    if (r == MB_OK && !a->force)
        r = mb_output_guard_replacements(others, other_count, a->force_hint, err);
    for (int i = 0; r == MB_OK && i < look_count; ++i)
        if (!a->force && !looks_force[i])
            r = mb_output_guard_replacements(&looks[i], 1, a->force_hint, err);
    free(others);
    free(inputs);
    return r;
}

/* ---------------------------------------------------------------- writing */

/* Every file of a bake is written into its output set's staging folder inside DIR and moved
 * into place by the set's commit (maskbake/output.h), report.json and the stamp last: a failed write
 * (a full disk, a file-size limit) or a kill leaves the previous bake's set as it was, or a
 * journal the next run finishes. A shard stages its part instead, as its own set. */
typedef struct staging {
    mb_output_set *set; /* NULL when none is staged */
    char dir[PATH_MAX]; /* its staging folder */
} staging;

/* Begins the output set and names each planned file inside its staging folder (f->staged).
 * A file that exists and that the folder's record does not own passed check_overwrite another
 * way (--force, a legacy report.json, a preview's tag): it may be replaced; any other must be
 * as the record says when the commit comes. */
static mb_result stage_begin(const mb_job_options *a, run_files *f, staging *s, mb_error *err)
{
    memset(s, 0, sizeof *s);
    mb_output_set_options so = {0};
    char group[64];
    so.force = a->force;
    so.force_hint = a->force_hint;
    if (a->bake.shard_count) {
        snprintf(group, sizeof group, "part-%d-of-%d", a->bake.shard_index, a->bake.shard_count);
        so.group = group;
    }
    mb_result r = mb_output_set_begin(a->out.path, &so, &s->set, err);
    if (r != MB_OK)
        return r;
    snprintf(s->dir, sizeof s->dir, "%s", mb_output_set_staging(s->set));
    for (int i = 0; i < f->total && r == MB_OK && !a->bake.shard_count; ++i) {
        const char *staged = NULL;
        struct stat st;
        if (!f->name[i])
            continue;
        /* Under force the set replaces every file already: no owner check (a whole file's hash) */
        const unsigned flags = !a->force && lstat(f->path[i], &st) == 0 &&
                                       mb_output_dir_owner(a->out.path, f->name[i], NULL) != MB_OUTPUT_OWNED
                                   ? MB_OUTPUT_FILE_FORCE
                                   : 0;
        if ((r = mb_output_set_add(s->set, f->name[i], file_wanted(f, i) ? flags : 0, &staged, err)) == MB_OK &&
            !(f->staged[i] = strdup(staged)))
            r = mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    }
    return r;
}

/* Commits the set when commit, then releases it with whatever is left in its staging folder. */
static mb_result stage_end(const char *out_dir, staging *s, int commit, mb_error *err)
{
    mb_result r = MB_OK;
    if (!s->set)
        return r;
    if (commit)
        r = mb_output_set_commit(s->set, err);
    mb_output_set_release(s->set);
    s->set = NULL;
    /* A failed write names the file it was writing by its own path, not the staged one. */
    char *at = commit || !err ? NULL : strstr(err->message, s->dir);
    size_t dl = strlen(s->dir);
    if (at && at[dl] == '/') {
        const size_t ol = strlen(out_dir);
        memmove(at + ol, at + dl, strlen(at + dl) + 1);
        memcpy(at, out_dir, ol);
    }
    s->dir[0] = 0;
    return r;
}

/* Points the settings' images at texture set k's staged files and names. */
static void point_outputs(mb_output *outputs, const run_files *f, int k)
{
    for (int i = 0; i < f->output_count; ++i) {
        outputs[i].path = f->staged[file_index(f, k, i)];
        outputs[i].name = f->name[file_index(f, k, i)];
    }
}

/* The staged path of texture set k's fixed file id. */
static const char *staged_fixed(const run_files *f, int k, int id)
{
    return f->staged[file_index(f, k, f->output_count + id)];
}

/* A float plane, or a byte mask widened to floats, streamed to an EXR row by row. */
typedef struct plane_rows {
    const float *plane;
    const uint8_t *bytes;
    int width;
} plane_rows;

static void plane_row(void *user, int y, float *row)
{
    const plane_rows *p = user;
    const size_t off = (size_t)y * (size_t)p->width;
    for (int x = 0; x < p->width; ++x)
        row[x] = p->plane ? p->plane[off + (size_t)x] : (float)p->bytes[off + (size_t)x];
}

static mb_result write_exr(const char *path, const float *plane, const uint8_t *bytes, int width, int height,
                           mb_error *err)
{
    plane_rows rows = {plane, bytes, width};
    mb_image_write_options wo = {MB_FORMAT_FLOAT, 1, 0, 0, 0};
    return mb_image_write_rows(path, width, height, 1, plane_row, &rows, &wo, err);
}

/* The first output of layout name, or NULL. */
static const mb_output *output_of_layout(const mb_job_options *a, const char *layout)
{
    for (int i = 0; i < a->gltf_output_count; ++i)
        if (!strcmp(a->outputs[i].layout.name, layout))
            return &a->outputs[i];
    return NULL;
}

/* The keep mask (one byte a triangle, caller frees) of low's triangles in texture set s; *kept
 * gets how many. */
static mb_result set_keep(const mb_job_options *a, const mb_mesh *low, const texture_set *s, unsigned char **keep,
                          size_t *kept, mb_error *err)
{
    *kept = 0;
    if (!(*keep = malloc(low->triangle_count ? low->triangle_count : 1)))
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", a->low.path);
    for (size_t t = 0; t < low->triangle_count; ++t)
        *kept += ((*keep)[t] = (unsigned char)set_holds(s, low, t));
    return MB_OK;
}

/* --material: the keep mask (one byte a triangle, caller frees) of the low poly's triangles of
 * that material, a name or an index; *index is the material's. */
static mb_result material_mask(const mb_job_options *a, const mb_mesh *low, size_t *index, unsigned char **keep,
                               mb_error *err)
{
    *keep = NULL;
    if (!low->triangle_materials || !low->material_count)
        return mb_error_set(err, MB_ERR_INPUT, "%s: has no materials, so " OPT("material") " %s selects nothing",
                            a->low.path, a->material);
    long i = -1;
    if (!job_parse_index(a->material, (long)low->material_count - 1, &i))
        for (size_t m = 0; m < low->material_count && i < 0; ++m)
            if (!strcmp(low->materials[m].name, a->material))
                i = (long)m;
    if (i < 0) {
        char names[512] = "";
        for (size_t m = 0, n = 0; m < low->material_count && n + 8 < sizeof names; ++m)
            n += (size_t)snprintf(names + n, sizeof names - n, "%s%zu '%s'", m ? ", " : "", m, low->materials[m].name);
        return mb_error_set(err, MB_ERR_INPUT, "%s: has no material '%s' (its materials: %s)", a->low.path,
                            a->material, names);
    }
    *index = (size_t)i;
    size_t kept = 0;
    mb_result r = set_keep(a, low, &(texture_set){.material = i}, keep, &kept, err);
    if (r != MB_OK || kept)
        return r;
    free(*keep);
    *keep = NULL;
    return mb_error_set(err, MB_ERR_INPUT, "%s: material %ld '%s' has no triangles", a->low.path, i,
                        low->materials[i].name);
}

/* Replaces *m by its triangles that keep marks. */
static mb_result keep_triangles(mb_mesh *m, const unsigned char *keep, const char *path, mb_error *err)
{
    mb_mesh sub;
    mb_result r = mb_mesh_select_triangles(m, keep, &sub, err);
    if (r != MB_OK) {
        char why[sizeof err->message];
        snprintf(why, sizeof why, "%s", err->message);
        return mb_error_set(err, r, "%s: %s", path, why);
    }
    mb_mesh_free(m);
    *m = sub;
    return MB_OK;
}

/* The loaders' warnings about the inputs: said as warnings and listed in report.json. */
typedef struct input_warnings {
    const mb_job_options *job;
    mb_report_lines lines;
} input_warnings;

static void say_input_warning(void *user, const char *message)
{
    input_warnings *w = user;
    job_say(w->job, MB_JOB_WARNING, message);
    mb_report_lines_add(&w->lines, message);
}

/* as_high: loaded as a high poly, flat-shaded where it is (its shading normals are all that is
 * read of its normals) and without its UVs (only the low poly's atlas is read), but with the UV
 * sets of its textures when textures (a material signal) are read. Warnings go to w. */
static mb_result load_mesh(const char *path, int require_uvs, int uv_set, int as_high, int textures, int threads,
                           input_warnings *w, mb_mesh *m, mb_error *err)
{
    mb_load_options lo = {.require_uvs = require_uvs, .uv_set = uv_set, .threads = threads, .flat_shading = as_high,
                          .skip_uvs = as_high, .texture_uvs = textures, .warning = say_input_warning,
                          .warning_user = w};
    return mb_mesh_load(path, &lo, m, err);
}

/* The low poly as the bake sees it: with --material only that material's triangles, and the
 * keep mask that chose them over the file's triangle_count ones (the cage's selection). */
typedef struct low_selection {
    unsigned char *keep; /* NULL without --material (owned) */
    size_t triangle_count;
} low_selection;

/* Loads the low poly and applies --material; *selected gets its keep mask. */
static mb_result load_low(const mb_job_options *a, mb_mesh *low, low_selection *selected, input_warnings *w,
                          mb_error *err)
{
    mb_result r = load_mesh(a->low.path, 1, a->uv_set, 0, 0, a->bake.threads, w, low, err);
    if (r != MB_OK || !a->material[0])
        return r;
    size_t material = 0;
    selected->triangle_count = low->triangle_count;
    if ((r = material_mask(a, low, &material, &selected->keep, err)) == MB_OK)
        r = keep_triangles(low, selected->keep, a->low.path, err);
    return r;
}

/* What names texture set s in messages: "" for the whole selection, else "material N 'name': ",
 * "tile 1002: " or "material N 'name', tile 1002: ". */
static void set_label(const texture_set *s, const mb_mesh *low, char *what, size_t size)
{
    int n = 0;
    what[0] = 0;
    if (s->material >= 0)
        n = snprintf(what, size, "material %ld '%s'%s", s->material, low->materials[s->material].name,
                     s->udim ? ", " : ": ");
    if (s->udim && n >= 0 && (size_t)n < size)
        snprintf(what + n, size - (size_t)n, "tile %d: ", s->udim);
}

/* The glTF's material follows the same sources as the maps: the ORM map when written, else
 * the constant metallic and smoothness as factors. --per-material and --udim: the file has a
 * material and a primitive per texture set, pointing at that set's maps: the low poly's
 * material (the materials without a set, having no triangles, are not in the file), for a
 * tile named "NAME.TILE" (a set of every material white, NAME the one baked material's). The
 * UVs stay as they are: a tile's REPEAT sampler reads its texture moved into [0, 1], as the
 * tile was baked. */
static mb_result write_gltf(const mb_job_options *a, const run_files *f, const mb_mesh *low, mb_error *err)
{
    const mb_output *orm = output_of_layout(a, "gltf-orm"), *mask = output_of_layout(a, "hdrp-mask"),
                    *normal = output_of_layout(a, "normal");
    mb_gltf_export_options go;
    memset(&go, 0, sizeof go);
    go.exact_uris = 1;
    go.orm_uri = orm ? orm->name : NULL;
    go.mask_uri = mask ? mask->name : NULL;
    go.normal_uri = normal ? normal->name : NULL;
    const char *model = f->path[file_index(f, 0, f->output_count + FILE_MODEL)];
    go.material_name = a->material[0] && low->materials ? low->materials[low->triangle_materials[0]].name : "maskbake";
    mb_gltf_material_maps *maps = NULL;
    mb_material *set_materials = NULL;
    uint32_t *set_of = NULL; /* each triangle's texture set */
    mb_mesh view = *low;
    if (a->per_material || a->udim) {
        maps = calloc((size_t)f->set_count, sizeof *maps);
        set_materials = calloc((size_t)f->set_count, sizeof *set_materials);
        set_of = malloc((low->triangle_count ? low->triangle_count : 1) * sizeof *set_of);
        if (!maps || !set_materials || !set_of) {
            free(maps), free(set_materials), free(set_of);
            return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
        }
        for (int k = 0; k < f->set_count; ++k) {
            const texture_set *s = &f->sets[k];
            maps[k].orm_uri = orm ? f->name[file_index(f, k, (int)(orm - a->outputs))] : NULL;
            maps[k].mask_uri = mask ? f->name[file_index(f, k, (int)(mask - a->outputs))] : NULL;
            maps[k].normal_uri = normal ? f->name[file_index(f, k, (int)(normal - a->outputs))] : NULL;
            mb_material *sm = &set_materials[k];
            if (s->material >= 0) {
                *sm = low->materials[s->material];
            } else {
                sm->base_color[0] = sm->base_color[1] = sm->base_color[2] = sm->base_color[3] = 1;
                sm->metallic = sm->roughness = 1;
                snprintf(sm->name, sizeof sm->name, "%s", go.material_name);
            }
            if (s->udim) {
                char named[sizeof sm->name];
                snprintf(named, sizeof named, "%.58s.%d", sm->name, s->udim);
                memcpy(sm->name, named, sizeof named);
            }
        }
        for (size_t t = 0; t < low->triangle_count; ++t) {
            set_of[t] = 0;
            for (int k = 0; k < f->set_count; ++k)
                if (set_holds(&f->sets[k], low, t)) {
                    set_of[t] = (uint32_t)k;
                    break;
                }
        }
        view.materials = set_materials;
        view.material_count = (size_t)f->set_count;
        view.triangle_materials = set_of;
        go.material_maps = maps;
    }
    go.binary = a->glb;
    /* The file keeps TEXCOORD_0..N-1 next to the baked set N: each is read from the low poly in
     * the same triangle order, so the model still works with materials that sample them. */
    float *lower[256] = {0};
    mb_result r = MB_OK;
    for (int set = 0; set < a->uv_set && r == MB_OK; ++set) {
        mb_mesh m = {0};
        mb_load_options lo = {.uv_set = set, .threads = a->bake.threads};
        unsigned char *keep = NULL;
        size_t material = 0;
        if ((r = mb_mesh_load(a->low.path, &lo, &m, err)) == MB_OK && a->material[0] &&
            (r = material_mask(a, &m, &material, &keep, err)) == MB_OK)
            r = keep_triangles(&m, keep, a->low.path, err);
        free(keep);
        if (r == MB_OK && m.uvs && m.triangle_count == low->triangle_count) {
            lower[set] = m.uvs;
            m.uvs = NULL;
        } else if (r == MB_OK) {
            r = mb_error_set(err, MB_ERR_INPUT, "%s: has no TEXCOORD_%d for the exported glTF", a->low.path, set);
        }
        mb_mesh_free(&m);
    }
    go.uv_set = a->uv_set;
    go.lower_uvs = (const float *const *)lower;
    if (r == MB_OK && !orm) {
        float metallic = 1, smoothness = 0;
        int m = mb_source_is_constant(&a->channels->source[MB_CH_METALLIC], &metallic);
        int s = mb_source_is_constant(&a->channels->source[MB_CH_SMOOTHNESS], &smoothness);
        if (!m || !s) {
            char text[PATH_MAX + 160];
            snprintf(text, sizeof text, "%s has no ORM map to carry the varying %s, so its factor is 1; add orm "
                     "to " OPT("outputs"), model, !m ? "metallic" : "smoothness");
            job_say(a, MB_JOB_WARNING, text);
        }
        go.has_factors = 1;
        go.metallic_factor = m ? metallic : 1.0f;
        go.roughness_factor = s ? 1.0f - smoothness : 1.0f;
    }
    if (r == MB_OK)
        r = mb_gltf_export(staged_fixed(f, 0, FILE_MODEL), &view, &go, err);
    for (int set = 0; set < a->uv_set; ++set)
        free(lower[set]);
    free(maps);
    free(set_materials);
    free(set_of);
    return r;
}

/* Texture set k's images (from the signals and the images the outputs read, decoded at the
 * bake's size, resampled where another) and EXR masks; a->outputs point at set k's files. */
static mb_result write_set(const mb_job_options *a, const run_files *f, int k, const mb_bake_result *res,
                           const float *const *planes, mb_error *err)
{
    const mb_source_expr *used[MB_CH_COUNT + 4 * JOB_MAX_OUTPUTS];
    int n = mb_outputs_sources(a->outputs, a->output_count, a->channels, used,
                               (int)(sizeof used / sizeof used[0]));
    mb_source_image_set images;
    const mb_source_image_options io = {res->width, res->height, 1};
    mb_result r = mb_source_images_open(&images, used, n, &io, err);
    if (r == MB_OK)
        r = mb_source_images_decode(&images, err);
    mb_source_inputs in;
    memset(&in, 0, sizeof in);
    in.width = res->width;
    in.height = res->height;
    in.images = &images;
    in.threads = res->stats.threads; /* the bake's own thread count, as a batch job split it */
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        in.signals[s] = planes[s];
    if (r == MB_OK)
        r = mb_outputs_write(a->outputs, a->output_count, a->channels, &in, err);
    mb_source_images_free(&images);
    const int w = res->width, h = res->height;
    if (r == MB_OK && a->channels_exr &&
        ((r = write_exr(staged_fixed(f, k, FILE_COVERAGE_EXR), NULL, res->coverage, w, h, err)) != MB_OK ||
         (r = write_exr(staged_fixed(f, k, FILE_MISS_EXR), NULL, res->miss, w, h, err)) != MB_OK))
        return r;
    if (r == MB_OK && f->wanted[FILE_AO_RAYS_EXR] && res->ao_rays &&
        ((r = write_exr(staged_fixed(f, k, FILE_AO_RAYS_EXR), res->ao_rays, NULL, w, h, err)) != MB_OK ||
         (r = write_exr(staged_fixed(f, k, FILE_AO_ERROR_EXR), res->ao_error, NULL, w, h, err)) != MB_OK))
        return r;
    return r;
}

static void say_warning(void *user, const char *text)
{
    job_say(user, MB_JOB_WARNING, text);
}

/* --preview and --report-html, drawn in the staging folder from the files just written there
 * (report.json included), so they move into place with the rest or not at all. The coverage,
 * misses and rays per texel come from the result when no EXR of them was written. */
static mb_result write_looks(const mb_job_options *a, const run_files *f, const staging *s, const mb_mesh *low,
                             const mb_bake_result *res, mb_error *err)
{
    if (!f->wanted[FILE_PREVIEW])
        return MB_OK;
    const int w = res->width, h = res->height;
    mb_preview_plane planes[4];
    int n = 0;
    if (!a->channels_exr && f->set_count == 1) { /* several sets' planes are gone by now */
        planes[n++] = (mb_preview_plane){"coverage.exr", w, h, NULL, res->coverage};
        planes[n++] = (mb_preview_plane){"miss.exr", w, h, NULL, res->miss};
        if (res->ao_rays)
            planes[n++] = (mb_preview_plane){"ao_rays.exr", w, h, res->ao_rays, NULL};
        if (res->ao_error)
            planes[n++] = (mb_preview_plane){"ao_error.exr", w, h, res->ao_error, NULL};
    }
    mb_preview_folder_options po = {0};
    po.out = staged_fixed(f, 0, FILE_PREVIEW);
    po.title_dir = a->out.path;
    po.low_mesh = low;
    po.planes = planes;
    po.plane_count = n;
    po.warning = say_warning;
    po.warning_user = (void *)a;
    po.force_hint = a->force_hint;
    mb_preview_sheet *sheet = malloc(sizeof *sheet);
    if (!sheet)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    mb_result r = mb_preview_folder(s->dir, &po, NULL, sheet, err);
    if (r == MB_OK && f->wanted[FILE_REPORT_HTML])
        r = mb_report_html_write(s->dir, staged_fixed(f, 0, FILE_REPORT_HTML), staged_fixed(f, 0, FILE_PREVIEW),
                                 sheet, err);
    mb_preview_sheet_free(sheet);
    free(sheet);
    return r;
}

/* ---------------------------------------------------------------- misses */

static double percent(uint64_t part, uint64_t whole)
{
    return whole ? 100.0 * (double)part / (double)whole : 0.0;
}

/* How far apart two boxes' extents are: the largest |log| of an axis's size ratio, with axes
 * (u, v) of the high poly's box swapped when swap is set (u = v: none). */
static double extent_mismatch(const double lo[2][3], const double hi[2][3], int u, int v)
{
    double worst = 0;
    for (int k = 0; k < 3; ++k) {
        const int j = k == u ? v : k == v ? u : k;
        const double a = hi[0][k] - lo[0][k], b = hi[1][j] - lo[1][j], scale = fmax(fmax(a, b), 1e-30);
        /* A flat axis (a plane) compares by its share of the box, not by a ratio of near zeros. */
        const double ra = fmax(a, 1e-3 * scale), rb = fmax(b, 1e-3 * scale);
        worst = fmax(worst, fabs(log(ra / rb)));
    }
    return worst;
}

/* A hint when the boxes match only under a 90-degree turn (a Y-up export against a Z-up one):
 * the turn's axis into text, else "". */
static void axis_turn_hint(const double lo[2][3], const double hi[2][3], char *text, size_t size)
{
    static const struct { int u, v; const char *what; } turns[] = {
        {1, 2, "X (a Y-up mesh against a Z-up one)"}, {0, 2, "Y"}, {0, 1, "Z"}};
    text[0] = 0;
    const double direct = extent_mismatch(lo, hi, 0, 0);
    for (size_t i = 0; i < sizeof turns / sizeof *turns; ++i) {
        const double turned = extent_mismatch(lo, hi, turns[i].u, turns[i].v);
        if (direct > log(1.25) && turned < log(1.1) && turned < 0.5 * direct) {
            snprintf(text, size, "; their boxes match under a 90-degree turn about %s: the meshes are probably "
                                 "exported with different up axes (export both with the same one)", turns[i].what);
            return;
        }
    }
}

/* More misses than allowed: the likely cause is two meshes in different units or places, so
 * the message gives both boxes, their size ratio and the distance between their centres. */
static mb_result miss_failure(const mb_job_options *a, const mb_bake_stats *st, const double lo[2][3],
                              const double hi[2][3], mb_error *err)
{
    double diag[2], centre[2][3], dist = 0;
    for (int m = 0; m < 2; ++m) {
        double d2 = 0;
        for (int k = 0; k < 3; ++k) {
            d2 += (hi[m][k] - lo[m][k]) * (hi[m][k] - lo[m][k]);
            centre[m][k] = 0.5 * (lo[m][k] + hi[m][k]);
        }
        diag[m] = sqrt(d2);
    }
    for (int k = 0; k < 3; ++k)
        dist += (centre[0][k] - centre[1][k]) * (centre[0][k] - centre[1][k]);
    dist = sqrt(dist);
    const double ratio = diag[0] > 0 ? diag[1] / diag[0] : INFINITY;
    char turn[160];
    axis_turn_hint(lo, hi, turn, sizeof turn);
    const char *cause = (ratio > 3 || ratio < 1.0 / 3) ? "the meshes are probably in different units (scale one)"
                        : turn[0] ? turn + 2
                        : dist > 0.25 * (diag[0] > diag[1] ? diag[0] : diag[1])
                            ? "the meshes are probably in different places (move one)"
                            : "the projection search may be too short (" OPT("ray_front") ", " OPT("ray_back")
                              ") or the cage wrong";
    return mb_error_set(err, MB_ERR_FAILED,
                        "%.1f%% of the %llu covered texels missed the high poly (more than " OPT("max_miss")
                        " %g): low poly "
                        "%s spans [%g %g %g]..[%g %g %g], high poly %s spans [%g %g %g]..[%g %g %g]; the high "
                        "poly's size is %.3gx the low poly's and their centres are %g apart: %s",
                        percent(st->miss_texels, st->covered_texels), (unsigned long long)st->covered_texels,
                        a->max_miss, a->low.path, lo[0][0], lo[0][1], lo[0][2], hi[0][0], hi[0][1], hi[0][2],
                        a->high.path, lo[1][0], lo[1][1], lo[1][2], hi[1][0], hi[1][1], hi[1][2], ratio, dist, cause);
}

/* A low poly every UV triangle of which has zero area (all corners on one point or one line,
 * the usual sign of a mesh exported without an unwrap) bakes nothing worth having, and a bake
 * that covered no texel made maps of padding alone: both fail, naming the UVs' bounds. st is
 * NULL before the bake (the zero-area check), else the bake's counts. */
static mb_result empty_failure(const mb_job_options *a, const mb_mesh *low, const mb_bake_stats *st, mb_error *err)
{
    float lo[2], hi[2];
    const size_t flat = mb_mesh_uv_bounds(low, lo, hi);
    if (!st)
        return mb_error_set(err, MB_ERR_FAILED, "%s: all %zu of its UV triangles (set %d) have zero area, their UVs "
                            "spanning [%g %g]..[%g %g]: nothing can be baked onto them; unwrap the low poly",
                            a->low.path, low->triangle_count, a->uv_set, lo[0], lo[1], hi[0], hi[1]);
    return mb_error_set(err, MB_ERR_FAILED, "%s: 0 of the %llu texels covered: its UVs (set %d) span [%g %g]..[%g %g] "
                        "and none of its %zu UV triangles (%zu of zero area) covers a texel at %dx%d%s", a->low.path,
                        (unsigned long long)st->texels, a->uv_set, lo[0], lo[1], hi[0], hi[1], low->triangle_count,
                        flat, st->width, st->height,
                        st->uv_wrap == MB_UV_WRAP_CLIP ? "; " OPT("uv_wrap") " clip bakes only the UV square" : "");
}

/* ---------------------------------------------------------------- the run */

/* mb_bake names its inputs by role ("low poly: ...", "cage: ..."): add the file, so the one
 * line names it as every error of a run does. */
static void name_inputs(const mb_job_options *a, mb_error *err)
{
    const struct { const char *role, *path; } inputs[3] = {
        {"low poly", a->low.path}, {"high poly", a->high.path}, {"cage", a->cage.path}};
    for (int i = 0; i < 3; ++i) {
        size_t n = strlen(inputs[i].role);
        if (!inputs[i].path || strncmp(err->message, inputs[i].role, n) || err->message[n] != ':')
            continue;
        char rest[sizeof err->message];
        snprintf(rest, sizeof rest, "%s", err->message + n);
        mb_error_set(err, MB_ERR_INPUT, "%s (%s)%s", inputs[i].path, inputs[i].role, rest); /* truncates */
        return;
    }
}

/* Above this fraction of projection hits on back faces, the high poly looks inside out. */
#define BACKFACE_WARN_FRACTION 0.05

/* Warnings (also with --quiet) about a bake that ran but may not be what was meant. */
/* Above this fraction of covered texels overlapping, a warning says how to bake apart. */
#define OVERLAP_WARN_FRACTION 0.03
/* Above this fraction of covered texels with AO exactly 0, the bake looks like a layering
 * problem. Measured at 256^2/64 (bench/real_assets.sh): DamagedHelmet 6.9%, ogre 17.8%, Wuson
 * 13.1% under --projection nearest; 1.5%, 3.3%, 0.7% under cage-first. */
#define AO_ZERO_WARN_FRACTION 0.05
/* Above this fraction of projection hits, --projection nearest's hit not being the first surface
 * met from outside (cage-first's) says the high poly is layered. Measured at 256^2 under nearest:
 * DamagedHelmet 26.0%, ogre 24.4%, Wuson 39.7%; the demo, sculpt and spheres fixtures 0-0.02%. */
#define OUTSIDE_IN_WARN_FRACTION 0.05

/* what is "" or, for one texture set of --per-material, "material N 'name': ". */
static void warn_about(const mb_job_options *a, const mb_bake_stats *st, const mb_mesh *low, const char *what)
{
    char text[PATH_MAX + 600];
    /* Several materials each laid out over the whole UV square (FlightHelmet) overlap wholesale;
     * the first triangle wins each texel, so the maps mix the materials. Within one material
     * (--material, a set of --per-material) only overlapping islands are left to say. */
    if (!a->material[0] && (double)st->overlap_texels > OVERLAP_WARN_FRACTION * (double)st->covered_texels) {
        const double pct = 100.0 * (double)st->overlap_texels / (double)st->covered_texels;
        if (low->material_count > 1 && !a->per_material)
            snprintf(text, sizeof text,
                     "%s: %.1f%% of the covered texels (%llu of %llu) are covered by more than one triangle, and its "
                     "%zu materials may each use the whole UV square: bake one set of maps per material with "
                     OPT("per_material") ", or one material with " OPT("material") " NAME|INDEX (maskbake info lists them)",
                     a->low.path, pct, (unsigned long long)st->overlap_texels, (unsigned long long)st->covered_texels,
                     low->material_count);
        else
            snprintf(text, sizeof text,
                     "%s: %s%.1f%% of the covered texels (%llu of %llu) are covered by more than one triangle "
                     "(overlapping or mirrored UV islands): the first triangle's bake wins each; lay the islands "
                     "out apart, or bake the parts one by one", a->low.path, what, pct,
                     (unsigned long long)st->overlap_texels, (unsigned long long)st->covered_texels);
        job_say(a, MB_JOB_WARNING, text);
    }
    if (st->inside_out_triangles) {
        snprintf(text, sizeof text,
                 "%s: %s%llu triangles form closed parts that are inside out (reversed winding or normals): "
                 "they were baked turned the right way (" OPT("backface") " auto)", a->high.path, what,
                 (unsigned long long)st->inside_out_triangles);
        job_say(a, MB_JOB_NOTE, text);
    }
    if (st->projection_hits && (double)st->backface_hits > BACKFACE_WARN_FRACTION * (double)st->projection_hits) {
        snprintf(text, sizeof text,
                 "%s: %s%llu of %llu projection hits (%.1f%%) met high-poly faces turned away from the low poly: "
                 "%s; they were %s (" OPT("backface") ")",
                 a->high.path, what, (unsigned long long)st->backface_hits, (unsigned long long)st->projection_hits,
                 100.0 * (double)st->backface_hits / (double)st->projection_hits,
                 st->backface == MB_BACKFACE_AUTO
                     ? "an open part of the high poly, or one whose faces turn both ways, may be inside out "
                       "(bake with " OPT("backface") " flip), or the projection meets parts from behind (shorten "
                       OPT("ray_front") " or give a " OPT("cage") ")"
                     : "the high poly looks inside out (reversed winding or normals), or the projection meets "
                       "parts from behind (a layered model: ogre and DamagedHelmet do on 7-9% of their hits)",
                 st->backface == MB_BACKFACE_FLIP ? "baked facing the low poly"
                 : st->backface == MB_BACKFACE_IGNORE ? "skipped" : "baked as they are");
        job_say(a, MB_JOB_WARNING, text);
    }
    if (st->covered_texels && (double)st->ao_zero_texels > AO_ZERO_WARN_FRACTION * (double)st->covered_texels) {
        const char *advice =
            a->cage.path ? "the cage may reach into or past other parts of the high poly; check the cage"
            : st->projection == MB_PROJECTION_NEAREST
                ? "the high poly looks layered (an outer shell over enclosed parts), and " OPT("projection") " nearest "
                  "bakes the enclosed surfaces; bake with " OPT("projection") " cage-first (the default), which takes the "
                  "first surface met coming in from " OPT("ray_front") " outside"
                : st->backface == MB_BACKFACE_AUTO && st->projection_hits &&
                          (double)st->backface_hits > BACKFACE_WARN_FRACTION * (double)st->projection_hits
                      ? "the projection meets the backs of open parts (see the back-face warning); " OPT("backface") " flip "
                        "bakes them facing the low poly, or shorten " OPT("ray_front") ", or give a " OPT("cage")
                      : "the projection may land inside enclosed or interpenetrating parts, or on parts floating within "
                        OPT("ray_front") " above the low poly; shorten " OPT("ray_front") ", give a " OPT("cage")
                        ", or compare with " OPT("projection") " nearest";
        snprintf(text, sizeof text, "%s: %s%.1f%% of the covered texels (%llu of %llu) baked AO exactly 0 (black, "
                 "every AO ray occluded): %s", a->high.path, what,
                 100.0 * (double)st->ao_zero_texels / (double)st->covered_texels,
                 (unsigned long long)st->ao_zero_texels, (unsigned long long)st->covered_texels, advice);
        job_say(a, MB_JOB_WARNING, text);
    }
    if (st->projection_hits &&
        (double)st->outside_in_disagreements > OUTSIDE_IN_WARN_FRACTION * (double)st->projection_hits) {
        snprintf(text, sizeof text, "%s: %s%.1f%% of the projection hits (%llu of %llu) are not the first surface met "
                 "coming in from " OPT("ray_front") " outside: the high poly looks layered, and " OPT("projection")
                 " nearest bakes the surfaces under the outer one; bake with " OPT("projection")
                 " cage-first (the default)", a->high.path, what,
                 100.0 * (double)st->outside_in_disagreements / (double)st->projection_hits,
                 (unsigned long long)st->outside_in_disagreements, (unsigned long long)st->projection_hits);
        job_say(a, MB_JOB_WARNING, text);
    }
    if (a->cage.path && st->cage_vertices_not_enclosing) {
        snprintf(text, sizeof text,
                 "%s: %s%llu of %zu cage vertices lie on or under the low poly (zero or negative offset along its "
                 "normal): a cage must enclose the low poly, or its rays start inside the surface and miss",
                 a->cage.path, what, (unsigned long long)st->cage_vertices_not_enclosing, low->vertex_count);
        job_say(a, MB_JOB_WARNING, text);
    }
    if (st->uv_clipped_triangles) {
        snprintf(text, sizeof text, "%s: %s%llu of %zu triangles reach outside the UV square%s and were clipped "
                 "(" OPT("uv_wrap") ")", a->low.path, what, (unsigned long long)st->uv_clipped_triangles, low->triangle_count,
                 st->uv_wrap == MB_UV_WRAP_REPEAT ? " even after moving them into their UV tile" : "");
        job_say(a, MB_JOB_WARNING, text);
    }
}

/* Adds a texture set's counts and seconds into the run's; the first set's resolved options
 * stand for all (every set is baked with the same settings). */
static void stats_add(mb_bake_stats *sum, const mb_bake_stats *st, int first)
{
    if (first) {
        const double shared_scene = sum->seconds_scene_build;
        *sum = *st;
        sum->seconds_scene_build += shared_scene;
        return;
    }
    sum->texels += st->texels;
    sum->covered_texels += st->covered_texels;
    sum->miss_texels += st->miss_texels;
    sum->overlap_texels += st->overlap_texels;
    sum->tiles_total += st->tiles_total;
    sum->tiles_baked += st->tiles_baked;
    mb_bake_stats_add_work(sum, st);
}

/* Whether the bake was asked to stop (a stop signal, or the batch the job runs in was
 * stopped): then err says so, and that nothing it staged is committed. */
static int stopped(const mb_job_options *a, mb_error *err)
{
    if (!a->bake.cancel || !a->bake.cancel(a->bake.cancel_user))
        return 0;
    char by[64] = "";
    if (a->stop_reason)
        a->stop_reason(a->user, by, sizeof by);
    mb_error_set(err, MB_ERR_FAILED, "%s: stopped%s before its outputs were committed: nothing in it changed",
                 a->out.path, by);
    return 1;
}

/* Prefixes err's message with what ("material N 'name': "). */
static void prefix_error(mb_error *err, const char *what)
{
    if (!what[0])
        return;
    char rest[sizeof err->message];
    snprintf(rest, sizeof rest, "%s", err->message);
    snprintf(err->message, sizeof err->message, "%s%s", what, rest);
}

static void progress(const mb_job_options *a, const char *stage, double fraction, double seconds)
{
    if (a->bake.progress)
        a->bake.progress(a->bake.progress_user, stage, fraction, seconds);
}

static mb_result run(const mb_job_options *o, mb_job_result *out, mb_error *errp)
{
    mb_job_options a;
    mb_output outputs[JOB_MAX_OUTPUTS];
    char *plain_paths[JOB_MAX_OUTPUTS] = {0}; /* the outputs' paths in out when the caller gave none */
    mb_channel_sources default_channels = {0};
    mb_error err = {{0}};
    mb_result r = job_resolve(o, &a, outputs, &default_channels, &err);
    const double t_start = a.start_seconds;
    const mb_mesh *loaded_high = a.high_mesh;
    const mb_high_scene *scene = a.high_scene;
    const mb_job_parts *parts = a.parts;
    run_files files;
    memset(&files, 0, sizeof files);
    staging stage;
    memset(&stage, 0, sizeof stage);
    input_warnings warned = {&a, {0}};
    json_t *owned_stamp = NULL; /* the stamp taken here (from identity_settings) */
    const json_t *stamp = a.stamp;
    mb_file_digests digests = {0};
    size_t out_dir_created = 0;
    mb_mesh low = {0}, high = {0}, cage = {0}, set_low = {0}, set_cage = {0};
    mb_bake_result res;
    memset(&res, 0, sizeof res);
    mb_high_scene *shared = NULL;
    mb_texture_system *textures = NULL; /* the high poly's, shared by the texture sets */
    mb_bake_stats *set_stats = NULL, sum;
    mb_report_material *report_materials = NULL;
    const char **set_files = NULL;
    char (*id_names)[sizeof ((mb_material *)0)->name] = NULL; /* the id regions' material names */
    const char **id_name_list = NULL;
    int id_name_count = 0;
    job_groups groups;
    memset(&groups, 0, sizeof groups);
    json_t *groups_json = NULL;

    memset(&sum, 0, sizeof sum);
    texture_set *sets = NULL;
    int set_count = 1;
    low_selection selected = {0};
    char skipped[1024], skipped_note[1200];
    double seconds_load = 0;
    char metallic_note[640];
    /* a.bake asks for exactly the signals the outputs read; the plan says if the high poly is. */
    mb_bake_plan plan;
    if (r != MB_OK || (r = mb_bake_plan_passes(NULL, &a.bake, &plan, &err)) != MB_OK)
        goto done;
    const int needs_high = plan.needs_high;
    const int grouped = a.groups == MB_JOB_GROUPS_NAME && needs_high && !parts; /* groups split the projection */
    const int split = a.per_material || a.udim; /* texture sets of parts of the low poly */
    const char *split_flag = a.per_material ? OPT("per_material") : OPT("udim");
    if (split && (parts || a.bake.shard_count)) {
        r = mb_error_set(&err, MB_ERR_USAGE, "%s: %s and " OPT("shard") " exclude each other", a.out.path, split_flag);
        goto done;
    }
    if (split && a.groups == MB_JOB_GROUPS_NAME) { /* groups match parts of the whole low poly, not of a set */
        r = mb_error_set(&err, MB_ERR_USAGE, "%s: %s and " OPT("groups") " exclude each other", a.out.path, split_flag);
        goto done;
    }
    if (split && (a.bake.signals & MB_SIGNAL_BIT(MB_SIG_HEIGHT)) && !a.bake.height_range_given) {
        r = mb_error_set(&err, MB_ERR_USAGE, "%s: a %s height map needs " OPT("height_range") " (each %s's map would have a "
                         "range of its own)", a.out.path, split_flag, a.per_material ? "material" : "tile");
        goto done;
    }
    if ((r = mb_job_check_inputs(&a, needs_high, &err)) != MB_OK)
        goto done;
    /* Image outputs need the OpenImageIO module (pack/image_module.c). It loads in the
     * background while the inputs are read; the run waits for it (and fails when it did not
     * load) before its work. */
    if (a.output_count > 0)
        mb_image_module_load_start();
    /* --per-material and --udim name their files after the low poly's materials and tiles: read
     * it before planning. */
    double t0 = mb_seconds_now();
    if (split && (r = load_low(&a, &low, &selected, &warned, &err)) != MB_OK)
        goto done;
    if ((r = plan_sets(&a, split ? &low : NULL, &sets, &set_count, skipped, sizeof skipped, &err)) != MB_OK)
        goto done;
    seconds_load = mb_seconds_now() - t0;
    r = plan_files(&a, sets, set_count, &files, &err); /* files owns sets now */
    sets = NULL;
    if (r != MB_OK || (r = check_overwrite(&a, &files, &digests, &err)) != MB_OK)
        goto done;
    if (!stamp && a.identity_settings &&
        (r = mb_job_identity(&a, a.identity_settings, &digests, 0, &owned_stamp, &err)) != MB_OK)
        goto done;
    if (owned_stamp)
        stamp = owned_stamp;
    if (parts && parts->check && (r = parts->check(parts->user, stamp, &err)) != MB_OK)
        goto done;
    if ((r = mb_job_out_dir_create(a.out.path, &out_dir_created, &err)) != MB_OK ||
        (r = stage_begin(&a, &files, &stage, &err)) != MB_OK)
        goto done;

    const char *notes[3];
    int note_count = 0;
    if (a.gltf && !a.channels->given[MB_CH_METALLIC]) {
        job_spell(&a, "no metallic source was given, so metallic is the specification's 0.5 and the glTF will render "
                      "half-metallic; set it with " OPT("metallic") " 0 (not a metal), " OPT("metallic") " 1, a source "
                      "such as material.metallic, or channels.metallic in a job", metallic_note, sizeof metallic_note);
        notes[note_count++] = metallic_note;
    }
    if (skipped[0]) {
        snprintf(skipped_note, sizeof skipped_note, "%s: no maps for the materials without triangles: %s", a.low.path,
                 skipped);
        notes[note_count++] = skipped_note;
    }

    /* Load. The high poly is only read when some output's source needs it. */
    const float *planes[MB_SIG_COUNT] = {0};
    double bbox_lo[2][3] = {{0}}, bbox_hi[2][3] = {{0}};
    t0 = mb_seconds_now();
    progress(&a, "load", 0, 0);
    if (!split && (r = load_low(&a, &low, &selected, &warned, &err)) != MB_OK)
        goto done;
    const mb_mesh *high_mesh = loaded_high ? loaded_high : &high;
    if (needs_high && !parts && !loaded_high &&
        (r = load_mesh(a.high.path, 0, 0, 1, mb_bake_reads_high_textures(&a.bake), a.bake.threads, &warned, &high, &err)) != MB_OK)
        goto done;
    if (a.cage.path && (r = load_mesh(a.cage.path, 0, a.uv_set, 0, 0, a.bake.threads, &warned, &cage, &err)) != MB_OK)
        goto done;
    if (selected.keep && a.cage.path && cage.triangle_count == selected.triangle_count &&
        (r = keep_triangles(&cage, selected.keep, a.cage.path, &err)) != MB_OK) /* the cage's triangles alike */
        goto done;
    if (grouped && (r = job_groups_match(&a, &low, high_mesh, &groups, &err)) != MB_OK)
        goto done;
    /* The OpenImageIO module loaded while the meshes were read; without it no output can be
     * written, so fail now, before the work. */
    if (a.output_count > 0 && (r = mb_image_module_load(&err)) != MB_OK)
        goto done;
    seconds_load += mb_seconds_now() - t0;
    progress(&a, "load", 1, seconds_load);
    if (stopped(&a, &err)) { /* a load cannot be cancelled: stop before the work instead */
        r = MB_ERR_FAILED;
        goto done;
    }
    /* Every texture set traces one scene of the high poly, built once: the caller's (a scene of
     * high_mesh: a batch's shared one) or, for several sets, one built here. */
    if (loaded_high && needs_high && scene) {
        a.bake.scene = scene;
    } else if (files.set_count > 1 && needs_high) {
        if ((r = mb_high_scene_build(high_mesh, &a.bake, &shared, &err)) != MB_OK) {
            name_inputs(&a, &err);
            goto done;
        }
        a.bake.scene = shared;
        sum.seconds_scene_build = mb_high_scene_build_seconds(shared); /* the sets' own say 0 */
    }
    /* Every texture set samples the high poly's textures through one texture system, so each
     * image is decoded and MIP-mapped once for the run, not once a set. Lookups do not depend
     * on the cache's state, so the bits are those of a system per set. When it cannot be opened
     * here, each set's bake opens its own as it would alone, and says why it cannot. */
    if (files.set_count > 1 && needs_high && !a.bake.textures && high_mesh->texture_file_count &&
        mb_bake_reads_high_textures(&a.bake) && mb_texture_system_create(high_mesh, &textures, NULL) == MB_OK)
        a.bake.textures = textures;
    if (!(set_stats = calloc((size_t)files.set_count, sizeof *set_stats))) {
        r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
        goto done;
    }

    double seconds_write = 0;
    for (int k = 0; k < files.set_count; ++k) {
        const mb_mesh *set_mesh = &low;
        char what[JOB_NAME_MAX + 40] = "";
        a.bake.cage = a.cage.path ? &cage : NULL; /* mb_bake checks it against the low poly */
        if (split) { /* this set's triangles, and the cage's alike */
            unsigned char *keep = NULL;
            size_t kept = 0;
            set_label(&files.sets[k], &low, what, sizeof what);
            if ((r = set_keep(&a, &low, &files.sets[k], &keep, &kept, &err)) == MB_OK &&
                (r = mb_mesh_select_triangles(&low, keep, &set_low, &err)) == MB_OK && a.cage.path &&
                cage.triangle_count == low.triangle_count && (r = mb_mesh_select_triangles(&cage, keep, &set_cage, &err)) == MB_OK)
                a.bake.cage = &set_cage;
            free(keep);
            if (r != MB_OK)
                goto done;
            set_mesh = &set_low;
        }
        if (set_mesh->triangle_count && mb_mesh_uv_bounds(set_mesh, (float[2]){0}, (float[2]){0}) ==
                                            set_mesh->triangle_count) {
            r = empty_failure(&a, set_mesh, NULL, &err);
            prefix_error(&err, what);
            goto done;
        }
        r = parts     ? parts->merge(parts->user, a.bake.progress, a.bake.progress_user, &res, &err)
            : grouped ? job_groups_bake(&a, set_mesh, high_mesh, &groups, &res, &err)
                      : mb_bake(set_mesh, needs_high ? high_mesh : NULL, &a.bake, &res, &err);
        if (r != MB_OK) {
            name_inputs(&a, &err);
            prefix_error(&err, what);
            stopped(&a, &err); /* "cancelled" said why */
            goto done;
        }
        for (int sg = 0; sg < MB_SIG_COUNT; ++sg)
            planes[sg] = res.signals[sg];
        if (k == 0 && res.stats.id_count && res.stats.id_source == MB_ID_MATERIAL && high_mesh &&
            high_mesh->material_count == res.stats.id_count) { /* the report's table; the high goes first */
            id_names = calloc(res.stats.id_count, sizeof *id_names);
            id_name_list = calloc(res.stats.id_count, sizeof *id_name_list);
            if (!id_names || !id_name_list) {
                r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
                goto done;
            }
            for (uint32_t i = 0; i < res.stats.id_count; ++i) {
                memcpy(id_names[i], high_mesh->materials[i].name, sizeof id_names[i]);
                id_name_list[i] = id_names[i];
            }
            id_name_count = (int)res.stats.id_count;
        }
        warn_about(&a, &res.stats, set_mesh, what);
        for (int i = 0; k == 0 && i < note_count; ++i) /* said once the bake ran, so a failed run says only why */
            job_say(&a, MB_JOB_NOTE, notes[i]);
        mb_mesh_bounds(set_mesh, bbox_lo[0], bbox_hi[0]);
        mb_mesh_bounds(high_mesh, bbox_lo[1], bbox_hi[1]);
        if (parts)
            memcpy(bbox_lo, parts->lo, sizeof bbox_lo), memcpy(bbox_hi, parts->hi, sizeof bbox_hi);

        const mb_bake_stats *st = &res.stats;
        if (!a.bake.shard_count && !st->covered_texels) { /* a shard's rows may hold no texel of the atlas */
            r = empty_failure(&a, set_mesh, st, &err);
            prefix_error(&err, what);
            goto done;
        }
        const double miss_fraction = st->covered_texels ? (double)st->miss_texels / (double)st->covered_texels : 0;
        if (needs_high && !a.bake.shard_count && miss_fraction > a.max_miss) { /* a shard's share says nothing */
            r = miss_failure(&a, st, bbox_lo, bbox_hi, &err);
            prefix_error(&err, what);
            goto done;
        }
        if (needs_high && !a.bake.shard_count && miss_fraction > 0.01) {
            char text[JOB_NAME_MAX + 720], turn[160];
            axis_turn_hint((const double(*)[3])bbox_lo, (const double(*)[3])bbox_hi, turn, sizeof turn);
            snprintf(text, sizeof text,
                     "%s%.1f%% of the covered texels (%llu of %llu) missed the high poly; padding filled them (see "
                     "miss.exr with " OPT("channels_exr") "; widen " OPT("ray_front") "/" OPT("ray_back")
                     " or give a " OPT("cage") ")%s", what,
                     100 * miss_fraction, (unsigned long long)st->miss_texels, (unsigned long long)st->covered_texels,
                     turn);
            job_say(&a, MB_JOB_WARNING, text);
        }

        t0 = mb_seconds_now();
        progress(&a, "write", 0, 0);
        if (a.bake.shard_count) { /* a part for maskbake merge instead of the outputs */
            if (!a.part_writer.write) {
                r = mb_error_set(&err, MB_ERR_USAGE, "%s: a shard needs a part writer (mb_job_options.part_writer)",
                                 a.out.path);
                goto done;
            }
            r = a.part_writer.write(a.part_writer.user, &res, (const double(*)[3])bbox_lo,
                                    (const double(*)[3])bbox_hi, stamp, stage.set, &err);
            if (r == MB_OK)
                r = stage_end(a.out.path, &stage, 1, &err);
            out->stats = res.stats;
            out->set_count = 1;
            out->seconds = mb_seconds_now() - t_start;
            goto done;
        }
        if (grouped && !groups_json && !(groups_json = job_groups_json(&a, &groups, &low, high_mesh))) {
            r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
            goto done;
        }
        if (k == files.set_count - 1) { /* the writes need only the low poly: return the memory */
            mb_high_scene_free(shared);
            shared = NULL;
            mb_texture_system_free(textures);
            textures = NULL;
            a.bake.textures = NULL;
            mb_mesh_free(&high);
        }
        point_outputs(outputs, &files, k);
        if ((r = write_set(&a, &files, k, &res, planes, &err)) != MB_OK)
            goto done;
        seconds_write += mb_seconds_now() - t0;
        set_stats[k] = res.stats;
        stats_add(&sum, &res.stats, k == 0);
        if (files.set_count > 1) { /* the next set's bake needs the memory, not these planes */
            mb_bake_result_free(&res);
            mb_mesh_free(&set_low);
            mb_mesh_free(&set_cage);
        }
    }
    t0 = mb_seconds_now();
    if (a.gltf && (r = write_gltf(&a, &files, &low, &err)) != MB_OK)
        goto done;
    seconds_write += mb_seconds_now() - t0;
    for (int i = 0; i < a.output_count; ++i) { /* the report names the layouts by their own files */
        outputs[i].path = o->outputs[i].path;
        outputs[i].name = o->outputs[i].name;
        if (!outputs[i].path && !(outputs[i].path = plain_paths[i] = stemmed_path(a.out.path, outputs[i].name, ""))) {
            r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
            goto done;
        }
    }

    mb_report report;
    memset(&report, 0, sizeof report);
    report.stats = &sum;
    report.options = &a.bake;
    report.result = files.set_count == 1 ? &res : NULL;
    report.channels = a.channels;
    report.images = a.outputs;
    report.image_count = a.output_count;
    report.base_smoothness = a.base_smoothness;
    report.normal_convention = a.normal_convention;
    report.max_miss = a.max_miss;
    report.notes = notes;
    report.note_count = note_count;
    report.input_warnings = (const char *const *)warned.lines.items;
    report.input_warning_count = warned.lines.count;
    report.low = a.low.path;
    report.high = a.high.path;
    report.cage = a.cage.path;
    report.outputs = files.all;
    report.output_count = files.count;
    if (split) { /* each set's files and counts */
        const int per_set = files.output_count + FILE_SET_FIXED;
        report_materials = calloc((size_t)files.set_count, sizeof *report_materials);
        set_files = calloc((size_t)(files.set_count * per_set), sizeof *set_files);
        if (!report_materials || !set_files) {
            r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory");
            goto done;
        }
        for (int k = 0; k < files.set_count; ++k) {
            mb_report_material *rm = &report_materials[k];
            if (files.sets[k].material >= 0) {
                rm->index = (size_t)files.sets[k].material;
                rm->name = low.materials[rm->index].name;
            }
            rm->udim = files.sets[k].udim;
            rm->stats = &set_stats[k];
            rm->outputs = set_files + k * per_set;
            for (int slot = 0; slot < per_set; ++slot)
                if (file_wanted(&files, file_index(&files, k, slot)))
                    set_files[k * per_set + rm->output_count++] = files.path[file_index(&files, k, slot)];
        }
        report.materials = report_materials;
        report.material_count = files.set_count;
        report.tiles = a.udim;
    }
    report.seconds_load = seconds_load;
    report.seconds_write = seconds_write;
    report.seconds_total = mb_seconds_now() - t_start;
    report.peak_rss_bytes = mb_peak_rss_bytes();
    report.plan = &plan;
    report.id_names = id_name_list;
    report.id_name_count = id_name_count;
    report.groups = groups_json;
    /* The sheet and page read report.json (the page shows its very figures, so their time is not
     * in its seconds); it is then touched, so it stays the newest file, what makes the outputs
     * the bake's own. */
    const char *staged_report = staged_fixed(&files, 0, FILE_REPORT);
    if ((r = mb_report_write(staged_report, &report, &err)) != MB_OK ||
        (r = write_looks(&a, &files, &stage, &low, &res, &err)) != MB_OK)
        goto done;
    if (files.wanted[FILE_PREVIEW] && utimensat(AT_FDCWD, staged_report, NULL, 0) != 0) {
        r = mb_error_set(&err, MB_ERR_OUTPUT, "%s: cannot touch: %s", run_file(&files, FILE_REPORT), strerror(errno));
        goto done;
    }
    if (stopped(&a, &err)) { /* the last moment the folder can stay as it was */
        r = MB_ERR_FAILED;
        goto done;
    }
    /* The stamp is the set's last file; a bake without one (a merge) leaves none of an earlier
     * bake's behind: the commit removes it as stale. */
    const char *staged_stamp = NULL;
    char record_path[PATH_MAX];
    struct stat record_st;
    const int legacy = snprintf(record_path, sizeof record_path, "%s/" MB_OUTPUT_RECORD, a.out.path) <
                           (int)sizeof record_path && lstat(record_path, &record_st) != 0; /* an older bake's folder */
    if (stamp && ((r = mb_output_set_add(stage.set, "stamp.json", legacy ? MB_OUTPUT_FILE_FORCE : 0, &staged_stamp,
                                         &err)) != MB_OK ||
                  (r = mb_stamp_write_file(staged_stamp, stamp, &err)) != MB_OK))
        goto done;
    if ((r = stage_end(a.out.path, &stage, 1, &err)) != MB_OK)
        goto done;
    progress(&a, "write", 1, mb_seconds_now() - t0);
    out->stats = sum;
    out->set_count = files.set_count;
    if (!(out->files = calloc((size_t)files.count + 1, sizeof *out->files)))
        r = mb_error_set(&err, MB_ERR_NOMEM, "out of memory"); /* committed: the folder holds the set */
    for (int i = 0; out->files && i < files.count; ++i)
        if ((out->files[out->file_count] = strdup(files.all[i])))
            ++out->file_count;
    out->seconds = mb_seconds_now() - t_start;

done:
    mb_image_module_load_wait(); /* a bake that failed before its work leaves no load running */
    stage_end(a.out.path ? a.out.path : ".", &stage, 0, r == MB_OK ? NULL : &err);
    if (r != MB_OK && a.out.path)
        remove_created_dirs(a.out.path, out_dir_created);
    json_decref(owned_stamp);
    mb_report_lines_free(&warned.lines);
    mb_file_digests_free(&digests);
    mb_high_scene_free(shared);
    mb_texture_system_free(textures);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&cage);
    mb_mesh_free(&set_low);
    mb_mesh_free(&set_cage);
    free(set_stats);
    free(report_materials);
    free(set_files);
    free(id_names);
    free(id_name_list);
    job_groups_free(&groups);
    json_decref(groups_json);
    free(sets);
    free(selected.keep);
    free_files(&files);
    mb_channel_sources_free(&default_channels);
    for (int i = 0; i < JOB_MAX_OUTPUTS; ++i)
        free(plain_paths[i]);
    if (r != MB_OK && errp) /* the one line, in the caller's spellings of the settings */
        job_spell(&a, err.message, errp->message, sizeof errp->message);
    if (r != MB_OK)
        mb_job_result_free(out);
    return r;
}

mb_result mb_job_run(const mb_job_options *o, mb_job_result *res, mb_error *err)
{
    mb_job_result unused;
    memset(res ? res : &unused, 0, sizeof *res);
    if (!o)
        return mb_error_set(err, MB_ERR_USAGE, "mb_job_run: no options");
    return run(o, res ? res : &unused, err);
}

void mb_job_result_free(mb_job_result *res)
{
    if (!res)
        return;
    for (size_t i = 0; i < res->file_count; ++i)
        free(res->files[i]);
    free(res->files);
    memset(res, 0, sizeof *res);
}

