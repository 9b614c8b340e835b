/* cmd_bake.c - `maskbake bake`: read the settings (flags and job file, cli/bake_args.c), bake
 * the signals the outputs' sources need, evaluate and write the packed images (pack/outputs.c),
 * the glTF and the report. */
#define _XOPEN_SOURCE 700
#include "cli/bake_args.h"
#include "cli/bake_job.h"
#include "cli/shard.h"
#include "cli/cli.h"
#include "cli/output_guard.h"
#include "cli/progress.h"
#include "cli/preview_folder.h"
#include "pack/image_oiio.h"
#include "cli/report.h"
#include "report/report_html.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define CMD "bake"

/* ---------------------------------------------------------------- files */

/* Every file a run writes: the packed images, the EXR masks, the model and the report. */
enum { FILE_COVERAGE_EXR, FILE_MISS_EXR, FILE_AO_RAYS_EXR, FILE_AO_ERROR_EXR, FILE_MODEL, FILE_MODEL_BIN,
       FILE_PREVIEW, FILE_REPORT_HTML, FILE_REPORT, FILE_FIXED };

typedef struct run_files {
    char fixed[FILE_FIXED][PATH_MAX];
    int wanted[FILE_FIXED];
    const char *all[BAKE_MAX_OUTPUTS + FILE_FIXED]; /* every path written, in order */
    int count;
} run_files;

static mb_result plan_files(const bake_args *a, run_files *f, mb_error *err)
{
    static const char *const names[FILE_FIXED] = {"coverage.exr", "miss.exr", "ao_rays.exr", "ao_error.exr",
                                                  "model.gltf", "model.bin", "preview.png", "report.html",
                                                  "report.json"};
    memset(f, 0, sizeof *f);
    for (int i = 0; i < FILE_FIXED; ++i) {
        const char *name = i == FILE_MODEL && a->glb ? "model.glb" : names[i];
        if (snprintf(f->fixed[i], sizeof f->fixed[i], "%s/%s", a->out.path, name) >= (int)sizeof f->fixed[i])
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", a->out.path);
    }
    f->wanted[FILE_COVERAGE_EXR] = f->wanted[FILE_MISS_EXR] = a->channels_exr;
    /* The adaptive AO's planes exist when the AO signal is baked (no constant AO). */
    f->wanted[FILE_AO_RAYS_EXR] = f->wanted[FILE_AO_ERROR_EXR] =
        a->channels_exr && (a->opts.signals & MB_SIGNAL_BIT(MB_SIG_AO)) && a->opts.ao_error > 0;
    f->wanted[FILE_MODEL] = a->want_gltf;
    f->wanted[FILE_MODEL_BIN] = a->want_gltf && !a->glb;
    f->wanted[FILE_PREVIEW] = a->preview || a->report_html; /* the page shows the sheet */
    f->wanted[FILE_REPORT_HTML] = a->report_html;
    f->wanted[FILE_REPORT] = 1;
    for (int i = 0; i < a->output_count; ++i)
        f->all[f->count++] = a->outputs[i].path;
    for (int i = 0; i < FILE_FIXED; ++i) {
        if (!f->wanted[i])
            continue;
        for (int j = 0; j < f->count; ++j)
            if (!strcmp(f->all[j], f->fixed[i]))
                return mb_error_set(err, MB_ERR_USAGE, "%s: an output of its own is named like that", f->fixed[i]);
        f->all[f->count++] = f->fixed[i];
    }
    return MB_OK;
}

/* Creates DIR and any missing parents (mkdir -p) and checks that it is a writable directory.
 * A component that exists but is not a directory, or cannot be created, is named. */
mb_result prepare_out_dir(const char *dir, mb_error *err)
{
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
        if (p[-1] != '/' && mkdir(path, 0777) != 0 && errno != EEXIST) {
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

/* Refuses outputs over the inputs (meshes and source images) or the files they reference, and
 * (without --force) over files no previous bake wrote: the rules of cli/output_guard.h. */
static mb_result check_overwrite(const bake_args *a, const run_files *f, mb_error *err)
{
    const mb_source_expr *used[MB_CH_COUNT + 4 * BAKE_MAX_OUTPUTS];
    int count = 0;
    size_t images = 0;
    for (int c = 0; c < MB_CH_COUNT; ++c)
        used[count++] = &a->channels.source[c];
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
        looks_force[look_count] = mb_image_is_preview_sheet(f->fixed[FILE_PREVIEW]);
        looks[look_count++] = f->fixed[FILE_PREVIEW];
    }
    if (f->wanted[FILE_REPORT_HTML]) {
        looks_force[look_count] = mb_html_is_maskbake_page(f->fixed[FILE_REPORT_HTML]);
        looks[look_count++] = f->fixed[FILE_REPORT_HTML];
    }
    const char **others = malloc((size_t)f->count * sizeof *others);
    size_t other_count = 0;
    for (int i = 0; others && i < f->count; ++i)
        if (f->all[i] != f->fixed[FILE_PREVIEW] && f->all[i] != f->fixed[FILE_REPORT_HTML])
            others[other_count++] = f->all[i];
    mb_result r = others ? mb_output_guard_check(inputs, n, others, other_count, a->force, err)
                         : mb_error_set(err, MB_ERR_NOMEM, "out of memory listing the outputs");
    for (int i = 0; r == MB_OK && i < look_count; ++i)
        r = mb_output_guard_check(inputs, n, &looks[i], 1, a->force || looks_force[i], err);
    free(others);
    free(inputs);
    return r;
}

/* ---------------------------------------------------------------- writing */

/* A note or warning on stderr, once: a line of text, or with --progress=json a JSON object
 * {"note": ...} / {"warning": ...} so the stream stays machine-readable. */
/* Every file of a bake is written into a staging folder inside DIR and moved into place only
 * once all are written, report.json last: a failed write (a full disk, a file-size limit)
 * leaves the previous bake's files and report as they were, so the next bake still owns them. */
typedef struct staging {
    char dir[PATH_MAX];                         /* "" when no staging folder exists */
    char *final_output[BAKE_MAX_OUTPUTS];       /* the outputs' own paths, while theirs point inside dir */
    char final_fixed[FILE_FIXED][PATH_MAX];
    const char *final_all[BAKE_MAX_OUTPUTS + FILE_FIXED]; /* files.all with the final paths */
} staging;

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

static mb_result stage_begin(bake_args *a, run_files *f, staging *s, mb_error *err)
{
    memset(s, 0, sizeof *s);
    /* The pid in the name lets a batch that stops this process find and remove the folder. */
    if (snprintf(s->dir, sizeof s->dir, "%s/.maskbake-%ld-XXXXXX", a->out.path, (long)getpid()) >=
        (int)sizeof s->dir)
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", a->out.path);
    if (!mkdtemp(s->dir)) {
        int e = errno;
        s->dir[0] = 0;
        return mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot create a staging folder: %s", a->out.path, strerror(e));
    }
    int n = 0;
    for (int i = 0; i < a->output_count; ++i) {
        size_t len = strlen(s->dir) + strlen(base_name(a->outputs[i].path)) + 2;
        char *staged = malloc(len);
        if (!staged)
            return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
        snprintf(staged, len, "%s/%s", s->dir, base_name(a->outputs[i].path));
        s->final_output[i] = a->outputs[i].path;
        s->final_all[n++] = s->final_output[i];
        a->outputs[i].path = staged;
    }
    for (int i = 0; i < FILE_FIXED; ++i) {
        memcpy(s->final_fixed[i], f->fixed[i], PATH_MAX);
        if (snprintf(f->fixed[i], sizeof f->fixed[i], "%s/%s", s->dir, base_name(s->final_fixed[i])) >=
            (int)sizeof f->fixed[i])
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", s->dir);
        if (f->wanted[i])
            s->final_all[n++] = s->final_fixed[i];
    }
    return MB_OK;
}

/* Moves the staged files into place (report.json last) when commit, then removes the staging
 * folder with whatever is left in it, and gives the outputs their own paths back. */
static mb_result stage_end(bake_args *a, run_files *f, staging *s, int commit, mb_error *err)
{
    mb_result r = MB_OK;
    if (!s->dir[0])
        return r;
    for (int i = 0; i < a->output_count && s->final_output[i]; ++i) {
        if (commit && r == MB_OK && rename(a->outputs[i].path, s->final_output[i]) != 0)
            r = mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot move into place: %s", s->final_output[i], strerror(errno));
        unlink(a->outputs[i].path);
        free(a->outputs[i].path);
        a->outputs[i].path = s->final_output[i];
    }
    for (int i = 0; i < FILE_FIXED; ++i) { /* FILE_REPORT is the last */
        if (commit && r == MB_OK && f->wanted[i] && access(f->fixed[i], F_OK) == 0 &&
            rename(f->fixed[i], s->final_fixed[i]) != 0)
            r = mb_error_set(err, MB_ERR_OUTPUT, "%s: cannot move into place: %s", s->final_fixed[i], strerror(errno));
        unlink(f->fixed[i]);
        memcpy(f->fixed[i], s->final_fixed[i], PATH_MAX);
    }
    rmdir(s->dir);
    /* A failed write names the file it was writing by its own path, not the staged one. */
    char *at = commit || !err ? NULL : strstr(err->message, s->dir);
    size_t dl = strlen(s->dir);
    if (at && at[dl] == '/') {
        const size_t ol = strlen(a->out.path);
        memmove(at + ol, at + dl, strlen(at + dl) + 1);
        memcpy(at, a->out.path, ol);
    }
    s->dir[0] = 0;
    return r;
}

static void tell(mb_progress *progress, const char *kind, const char *text)
{
    mb_progress_finish(progress);
    if (progress->mode == MB_PROGRESS_JSON) {
        json_t *o = json_object();
        json_object_set_new(o, kind, json_string(text));
        char *line = json_dumps(o, JSON_COMPACT);
        if (line)
            fprintf(stderr, "%s\n", line);
        free(line);
        json_decref(o);
    } else {
        fprintf(stderr, "maskbake bake: %s: %s\n", kind, text);
    }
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
    mb_image_write_options wo = {MB_FORMAT_FLOAT, 1, 0};
    return mb_image_write_rows(path, width, height, 1, plane_row, &rows, &wo, err);
}

/* The first output of layout name, or NULL. */
static const mb_output *output_of_layout(const bake_args *a, const char *layout)
{
    for (int i = 0; i < a->exr_first; ++i)
        if (!strcmp(a->outputs[i].layout.name, layout))
            return &a->outputs[i];
    return NULL;
}

/* --material: the keep mask (one byte a triangle, caller frees) of the low poly's triangles of
 * that material, a name or an index; *index is the material's. */
static mb_result material_mask(const bake_args *a, const mb_mesh *low, size_t *index, unsigned char **keep,
                               mb_error *err)
{
    *keep = NULL;
    if (!low->triangle_materials || !low->material_count)
        return mb_error_set(err, MB_ERR_INPUT, "%s: has no materials, so --material %s selects nothing", a->low.path,
                            a->material);
    long i = -1;
    if (!mb_cli_parse_int(a->material, 0, (long)low->material_count - 1, &i))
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
    if (!(*keep = malloc(low->triangle_count ? low->triangle_count : 1)))
        return mb_error_set(err, MB_ERR_NOMEM, "%s: out of memory", a->low.path);
    size_t kept = 0;
    for (size_t t = 0; t < low->triangle_count; ++t)
        kept += ((*keep)[t] = low->triangle_materials[t] == (uint32_t)i);
    if (kept)
        return MB_OK;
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

/* The glTF's material follows the same sources as the maps: the ORM map when written, else
 * the constant metallic and smoothness as factors. */
static mb_result write_gltf(const bake_args *a, const run_files *f, const mb_mesh *low, mb_progress *progress,
                            mb_error *err)
{
    const mb_output *orm = output_of_layout(a, "gltf-orm"), *mask = output_of_layout(a, "hdrp-mask"),
                    *normal = output_of_layout(a, "normal");
    mb_gltf_export_options go;
    memset(&go, 0, sizeof go);
    go.exact_uris = 1;
    go.orm_uri = orm ? orm->name : NULL;
    go.mask_uri = mask ? mask->name : NULL;
    go.normal_uri = normal ? normal->name : NULL;
    go.material_name = a->material[0] && low->materials ? low->materials[low->triangle_materials[0]].name : "maskbake";
    go.binary = a->glb;
    /* The file keeps TEXCOORD_0..N-1 next to the baked set N: each is read from the low poly in
     * the same triangle order, so the model still works with materials that sample them. */
    float *lower[256] = {0};
    mb_result r = MB_OK;
    for (int set = 0; set < a->uv_set && r == MB_OK; ++set) {
        mb_mesh m = {0};
        mb_load_options lo = {.uv_set = set, .threads = a->opts.threads};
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
        int m = mb_source_is_constant(&a->channels.source[MB_CH_METALLIC], &metallic);
        int s = mb_source_is_constant(&a->channels.source[MB_CH_SMOOTHNESS], &smoothness);
        if (!m || !s) {
            char text[PATH_MAX + 160];
            snprintf(text, sizeof text, "%s has no ORM map to carry the varying %s, so its factor is 1; add orm "
                     "to --outputs", f->fixed[FILE_MODEL], !m ? "metallic" : "smoothness");
            tell(progress, "warning", text);
        }
        go.has_factors = 1;
        go.metallic_factor = m ? metallic : 1.0f;
        go.roughness_factor = s ? 1.0f - smoothness : 1.0f;
    }
    if (r == MB_OK)
        r = mb_gltf_export(f->fixed[FILE_MODEL], low, &go, err);
    for (int set = 0; set < a->uv_set; ++set)
        free(lower[set]);
    return r;
}

/* The images the outputs read, decoded at the bake's size (resampled where another). */
static mb_result write_outputs(const bake_args *a, const run_files *f, const mb_mesh *low,
                               const mb_bake_result *res, const float *const *planes, mb_progress *progress,
                               mb_error *err)
{
    const mb_source_expr *used[MB_CH_COUNT + 4 * BAKE_MAX_OUTPUTS];
    int n = mb_outputs_sources(a->outputs, a->output_count, &a->channels, used,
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
    for (int s = 0; s < MB_SIG_COUNT; ++s)
        in.signals[s] = planes[s];
    if (r == MB_OK)
        r = mb_outputs_write(a->outputs, a->output_count, &a->channels, &in, err);
    mb_source_images_free(&images);
    const int w = res->width, h = res->height;
    if (r == MB_OK && a->channels_exr &&
        ((r = write_exr(f->fixed[FILE_COVERAGE_EXR], NULL, res->coverage, w, h, err)) != MB_OK ||
         (r = write_exr(f->fixed[FILE_MISS_EXR], NULL, res->miss, w, h, err)) != MB_OK))
        return r;
    if (r == MB_OK && f->wanted[FILE_AO_RAYS_EXR] && res->ao_rays &&
        ((r = write_exr(f->fixed[FILE_AO_RAYS_EXR], res->ao_rays, NULL, w, h, err)) != MB_OK ||
         (r = write_exr(f->fixed[FILE_AO_ERROR_EXR], res->ao_error, NULL, w, h, err)) != MB_OK))
        return r;
    if (r == MB_OK && a->want_gltf)
        r = write_gltf(a, f, low, progress, err);
    return r;
}

/* --preview and --report-html, drawn in the staging folder from the files just written there
 * (report.json included), so they move into place with the rest or not at all. The coverage,
 * misses and rays per texel come from the result when no EXR of them was written. */
static mb_result write_looks(const bake_args *a, const run_files *f, const staging *s, const mb_mesh *low,
                             const mb_bake_result *res, mb_error *err)
{
    if (!f->wanted[FILE_PREVIEW])
        return MB_OK;
    const int w = res->width, h = res->height;
    mb_preview_plane planes[4];
    int n = 0;
    if (!a->channels_exr) {
        planes[n++] = (mb_preview_plane){"coverage.exr", w, h, NULL, res->coverage};
        planes[n++] = (mb_preview_plane){"miss.exr", w, h, NULL, res->miss};
        if (res->ao_rays)
            planes[n++] = (mb_preview_plane){"ao_rays.exr", w, h, res->ao_rays, NULL};
        if (res->ao_error)
            planes[n++] = (mb_preview_plane){"ao_error.exr", w, h, res->ao_error, NULL};
    }
    mb_preview_folder_options po = {0};
    po.out = f->fixed[FILE_PREVIEW];
    po.title_dir = a->out.path;
    po.low_mesh = low;
    po.planes = planes;
    po.plane_count = n;
    po.command = CMD;
    mb_preview_sheet *sheet = malloc(sizeof *sheet);
    if (!sheet)
        return mb_error_set(err, MB_ERR_NOMEM, "out of memory");
    mb_result r = mb_preview_folder(s->dir, &po, NULL, sheet, err);
    if (r == MB_OK && f->wanted[FILE_REPORT_HTML])
        r = mb_report_html_write(s->dir, f->fixed[FILE_REPORT_HTML], f->fixed[FILE_PREVIEW], sheet, err);
    free(sheet);
    return r;
}

/* ---------------------------------------------------------------- misses */

static double percent(uint64_t part, uint64_t whole)
{
    return whole ? 100.0 * (double)part / (double)whole : 0.0;
}

/* More misses than allowed: the likely cause is two meshes in different units or places, so
 * the message gives both boxes, their size ratio and the distance between their centres. */
static mb_result miss_failure(const bake_args *a, const mb_bake_stats *st, const double lo[2][3],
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
    const char *cause = (ratio > 3 || ratio < 1.0 / 3) ? "the meshes are probably in different units (scale one)"
                        : dist > 0.25 * (diag[0] > diag[1] ? diag[0] : diag[1])
                            ? "the meshes are probably in different places (move one)"
                            : "the projection search may be too short (--ray-front, --ray-back) or the cage wrong";
    return mb_error_set(err, MB_ERR_FAILED,
                        "%.1f%% of the %llu covered texels missed the high poly (more than --max-miss %g): low poly "
                        "%s spans [%g %g %g]..[%g %g %g], high poly %s spans [%g %g %g]..[%g %g %g]; the high "
                        "poly's size is %.3gx the low poly's and their centres are %g apart: %s",
                        percent(st->miss_texels, st->covered_texels), (unsigned long long)st->covered_texels,
                        a->max_miss, a->low.path, lo[0][0], lo[0][1], lo[0][2], hi[0][0], hi[0][1], hi[0][2],
                        a->high.path, lo[1][0], lo[1][1], lo[1][2], hi[1][0], hi[1][1], hi[1][2], ratio, dist, cause);
}

/* ---------------------------------------------------------------- the command */

/* mb_bake names its inputs by role ("low poly: ...", "cage: ..."): add the file, so the one
 * line names it as every error of this command does. */
static void name_inputs(const bake_args *a, mb_error *err)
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

static void warn_about(const bake_args *a, const mb_bake_stats *st, const mb_mesh *low, mb_progress *progress)
{
    char text[PATH_MAX + 400];
    /* Several materials each laid out over the whole UV square (FlightHelmet) overlap wholesale;
     * the first triangle wins each texel, so the maps mix the materials. */
    if (!a->material[0] && (double)st->overlap_texels > OVERLAP_WARN_FRACTION * (double)st->covered_texels) {
        const double pct = 100.0 * (double)st->overlap_texels / (double)st->covered_texels;
        if (low->material_count > 1)
            snprintf(text, sizeof text,
                     "%s: %.1f%% of the covered texels (%llu of %llu) are covered by more than one triangle, and its "
                     "%zu materials may each use the whole UV square: bake one at a time with --material NAME|INDEX "
                     "(maskbake info lists them)", a->low.path, pct, (unsigned long long)st->overlap_texels,
                     (unsigned long long)st->covered_texels, low->material_count);
        else
            snprintf(text, sizeof text,
                     "%s: %.1f%% of the covered texels (%llu of %llu) are covered by more than one triangle "
                     "(overlapping or mirrored UV islands): the first triangle's bake wins each; lay the islands "
                     "out apart, or bake the parts one by one", a->low.path, pct,
                     (unsigned long long)st->overlap_texels, (unsigned long long)st->covered_texels);
        tell(progress, "warning", text);
    }
    if (st->projection_hits && (double)st->backface_hits > BACKFACE_WARN_FRACTION * (double)st->projection_hits) {
        snprintf(text, sizeof text,
                 "%s: %llu of %llu projection hits (%.1f%%) met high-poly faces turned away from the low poly: the "
                 "high poly looks inside out (reversed winding or normals); they were %s (--backface)",
                 a->high.path, (unsigned long long)st->backface_hits, (unsigned long long)st->projection_hits,
                 100.0 * (double)st->backface_hits / (double)st->projection_hits,
                 st->backface == MB_BACKFACE_FLIP ? "baked facing the low poly"
                 : st->backface == MB_BACKFACE_IGNORE ? "skipped" : "baked as they are");
        tell(progress, "warning", text);
    }
    if (a->cage.path && st->cage_vertices_not_enclosing) {
        snprintf(text, sizeof text,
                 "%s: %llu of %zu cage vertices lie on or under the low poly (zero or negative offset along its "
                 "normal): a cage must enclose the low poly, or its rays start inside the surface and miss",
                 a->cage.path, (unsigned long long)st->cage_vertices_not_enclosing, low->vertex_count);
        tell(progress, "warning", text);
    }
    if (st->uv_clipped_triangles) {
        snprintf(text, sizeof text, "%s: %llu of %zu triangles reach outside the UV square%s and were clipped (--uv-wrap)",
                 a->low.path, (unsigned long long)st->uv_clipped_triangles, low->triangle_count,
                 st->uv_wrap == MB_UV_WRAP_REPEAT ? " even after moving them into their UV tile" : "");
        tell(progress, "warning", text);
    }
}

static mb_result load_mesh(const char *path, int require_uvs, int uv_set, int threads, mb_mesh *m, mb_error *err)
{
    mb_load_options lo = {.require_uvs = require_uvs, .uv_set = uv_set, .threads = threads};
    return mb_mesh_load(path, &lo, m, err);
}

/* The bake, or with parts the merge of a sharded bake's parts in place of mb_bake. */
static int bake_run(int argc, char **argv, const shard_parts *parts)
{
    double t_start = mb_seconds_now();
    bake_args a;
    int code = bake_args_parse(argc, argv, BAKE_CMD_BAKE, &a);
    if (code)
        return code == -1 ? 0 : code;
    if (parts)
        a.opts.shard_index = a.opts.shard_count = 0;
    a.argc = argc;
    a.argv = argv;
    code = mb_bake_job_run(&a, t_start, NULL, parts);
    bake_args_free(&a);
    return code;
}

int mb_bake_job_run(bake_args *ap, double t_start, const mb_mesh *loaded_high, const shard_parts *parts)
{
    bake_args a = *ap; /* the body reads a.; *ap keeps ownership and is freed by the caller */
    mb_error err = {{0}};
    mb_result r;
    run_files files;
    /* a.opts asks for exactly the signals the outputs read; the plan says if the high poly is. */
    mb_bake_plan plan;
    if ((r = mb_bake_plan_passes(NULL, &a.opts, &plan, &err)) != MB_OK) {
        return mb_cli_fail(CMD, r, &err);
    }
    const int needs_high = plan.needs_high;
    if ((r = bake_args_check_inputs(&a, needs_high, &err)) != MB_OK || (r = plan_files(&a, &files, &err)) != MB_OK ||
        (r = check_overwrite(&a, &files, &err)) != MB_OK || (r = prepare_out_dir(a.out.path, &err)) != MB_OK) {
        return mb_cli_fail(CMD, r, &err);
    }
    staging stage;
    if ((r = stage_begin(&a, &files, &stage, &err)) != MB_OK) {
        stage_end(&a, &files, &stage, 0, &err);
        bake_args_free(&a);
        return mb_cli_fail(CMD, r, &err);
    }

    mb_progress progress;
    mb_progress_init(&progress, a.progress, stderr);
    const char *notes[2];
    int note_count = 0;
    if (a.want_gltf && !a.channels.given[MB_CH_METALLIC])
        notes[note_count++] = "no metallic source was given, so metallic is the specification's 0.5 and the glTF "
                              "will render half-metallic; set it with --metallic 0 (not a metal), --metallic 1, a "
                              "source such as material.metallic, or channels.metallic in a job";
    a.opts.progress = mb_progress_update;
    a.opts.progress_user = &progress;

    /* Load. The high poly is only read when some output's source needs it. */
    mb_mesh low = {0}, high = {0}, cage = {0};
    mb_bake_result res;
    memset(&res, 0, sizeof res);
    const float *planes[MB_SIG_COUNT] = {0};
    double bbox_lo[2][3] = {{0}}, bbox_hi[2][3] = {{0}};
    double t0 = mb_seconds_now();
    mb_progress_update(&progress, "load", 0, 0);
    if ((r = load_mesh(a.low.path, 1, a.uv_set, a.opts.threads, &low, &err)) != MB_OK)
        goto done;
    const mb_mesh *high_mesh = loaded_high ? loaded_high : &high;
    if (needs_high && !parts && !loaded_high && (r = load_mesh(a.high.path, 0, 0, a.opts.threads, &high, &err)) != MB_OK)
        goto done;
    free(high.uvs); /* only the low poly's atlas is read: 24 bytes a triangle back before the BVH build */
    high.uvs = NULL;
    if (a.cage.path) {
        if ((r = load_mesh(a.cage.path, 0, a.uv_set, a.opts.threads, &cage, &err)) != MB_OK)
            goto done;
        a.opts.cage = &cage; /* mb_bake checks it against the low poly */
    }
    if (a.material[0]) { /* the bake sees only that material's triangles, the cage's alike */
        unsigned char *keep = NULL;
        size_t material = 0, keep_size = low.triangle_count;
        if ((r = material_mask(&a, &low, &material, &keep, &err)) == MB_OK &&
            (r = keep_triangles(&low, keep, a.low.path, &err)) == MB_OK && a.cage.path)
            r = cage.triangle_count == keep_size ? keep_triangles(&cage, keep, a.cage.path, &err) : MB_OK;
        free(keep);
        if (r != MB_OK)
            goto done;
    }
    double seconds_load = mb_seconds_now() - t0;
    mb_progress_update(&progress, "load", 1, seconds_load);

    r = parts ? shard_parts_merge(parts, a.opts.progress, a.opts.progress_user, &res, &err)
              : mb_bake(&low, needs_high ? high_mesh : NULL, &a.opts, &res, &err);
    if (r != MB_OK) {
        name_inputs(&a, &err);
        goto done;
    }
    for (int sg = 0; sg < MB_SIG_COUNT; ++sg)
        planes[sg] = res.signals[sg];
    warn_about(&a, &res.stats, &low, &progress);
    for (int i = 0; i < note_count; ++i) /* said once the bake ran, so a failed run says only why */
        tell(&progress, "note", notes[i]);
    mb_mesh_bounds(&low, bbox_lo[0], bbox_hi[0]);
    mb_mesh_bounds(high_mesh, bbox_lo[1], bbox_hi[1]);
    if (parts)
        memcpy(bbox_lo, parts->lo, sizeof bbox_lo), memcpy(bbox_hi, parts->hi, sizeof bbox_hi);
    mb_mesh_free(&high); /* the write step needs only the low poly: return the memory */

    const mb_bake_stats *st = &res.stats;
    const double miss_fraction = st->covered_texels ? (double)st->miss_texels / (double)st->covered_texels : 0;
    if (needs_high && !a.opts.shard_count && miss_fraction > a.max_miss) { /* a shard's share says nothing */
        r = miss_failure(&a, st, bbox_lo, bbox_hi, &err);
        goto done;
    }
    if (needs_high && !a.opts.shard_count && miss_fraction > 0.01) {
        char text[512];
        snprintf(text, sizeof text,
                 "%.1f%% of the covered texels (%llu of %llu) missed the high poly; padding filled them (see "
                 "miss.exr with --channels-exr; widen --ray-front/--ray-back or give a --cage)",
                 100 * miss_fraction, (unsigned long long)st->miss_texels, (unsigned long long)st->covered_texels);
        tell(&progress, "warning", text);
    }

    t0 = mb_seconds_now();
    mb_progress_update(&progress, "write", 0, 0);
    if (a.opts.shard_count) { /* a part for maskbake merge instead of the outputs */
        if (!a.argv) {
            r = mb_error_set(&err, MB_ERR_USAGE, "%s: a shard of a batch job (use maskbake batch --shard-jobs, "
                             "or maskbake bake --shard)", a.out.path);
            goto done;
        }
        r = shard_write_part(&a, a.argc, a.argv, &res, (const double(*)[3])bbox_lo, (const double(*)[3])bbox_hi, &err);
        goto done;
    }
    if ((r = write_outputs(&a, &files, &low, &res, planes, &progress, &err)) != MB_OK)
        goto done;
    double seconds_write = mb_seconds_now() - t0;

    mb_report report;
    memset(&report, 0, sizeof report);
    report.stats = &res.stats;
    report.options = &a.opts;
    report.result = &res;
    report.channels = &a.channels;
    report.images = a.outputs;
    report.image_count = a.output_count;
    report.base_smoothness = a.base_smoothness;
    report.normal_convention = a.normal_convention;
    report.max_miss = a.max_miss;
    report.notes = notes;
    report.note_count = note_count;
    report.low = a.low.path;
    report.high = a.high.path;
    report.cage = a.cage.path;
    report.outputs = stage.final_all;
    report.output_count = files.count;
    report.seconds_load = seconds_load;
    report.seconds_write = seconds_write;
    report.seconds_total = mb_seconds_now() - t_start;
    report.peak_rss_bytes = mb_peak_rss_bytes();
    report.plan = &plan;
    /* The sheet and page read report.json (the page shows its very figures, so their time is not
     * in its seconds); it is then touched, so it stays the newest file, what makes the outputs
     * the bake's own. */
    if ((r = mb_report_write(files.fixed[FILE_REPORT], &report, &err)) != MB_OK ||
        (r = write_looks(&a, &files, &stage, &low, &res, &err)) != MB_OK)
        goto done;
    if (files.wanted[FILE_PREVIEW] && utimensat(AT_FDCWD, files.fixed[FILE_REPORT], NULL, 0) != 0) {
        r = mb_error_set(&err, MB_ERR_OUTPUT, "%s: cannot touch: %s", files.fixed[FILE_REPORT], strerror(errno));
        goto done;
    }
    if ((r = stage_end(&a, &files, &stage, 1, &err)) != MB_OK)
        goto done;
    mb_progress_update(&progress, "write", 1, mb_seconds_now() - t0);
    mb_progress_finish(&progress);
    if (!a.quiet)
        printf("maskbake bake: %dx%d, %llu of %llu texels covered (%.1f%% missed, %.1f%% overlapping), %.2f Mrays in "
               "%.2f s -> %s\n",
               res.width, res.height, (unsigned long long)st->covered_texels, (unsigned long long)st->texels,
               percent(st->miss_texels, st->covered_texels), percent(st->overlap_texels, st->covered_texels),
               (double)(st->rays_ao + st->rays_projection) * 1e-6, mb_seconds_now() - t_start, a.out.path);

done:
    stage_end(&a, &files, &stage, 0, r == MB_OK ? NULL : &err);
    mb_progress_finish(&progress);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&cage);
    return r == MB_OK ? 0 : mb_cli_fail(CMD, r, &err);
}

int mb_cmd_bake(int argc, char **argv)
{
    return bake_run(argc, argv, NULL);
}

int mb_cmd_bake_from_parts(int argc, char **argv, const shard_parts *parts)
{
    return bake_run(argc, argv, parts);
}
