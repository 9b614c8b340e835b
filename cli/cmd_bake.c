/* cmd_bake.c - `maskbake bake`: load, bake, write the mask map, ORM map, glTF and report. */
#define _XOPEN_SOURCE 700
#include "cli/cli.h"
#include "cli/output_guard.h"
#include "cli/progress.h"
#include "cli/report.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define CMD "bake"

static const char usage_text[] =
    "usage: maskbake bake --low LOW --high HIGH --out DIR [options]\n"
    "\n"
    "Bakes ambient occlusion of the high poly onto the low poly's UV atlas and writes, in DIR:\n"
    "mask.png (HDRP mask map: R metallic, G AO, B detail mask, A smoothness; linear),\n"
    "orm.png (glTF occlusion/roughness/metallic), model.gltf + model.bin (or model.glb),\n"
    "report.json, and on request ao.exr, coverage.exr, miss.exr. DIR is created if missing,\n"
    "with its parents. Every file is written under a temporary name, then renamed.\n"
    "\n"
    "inputs:\n"
    "  --low MESH          low poly with UVs (OBJ, PLY, OFF, STL, glTF, GLB)      [required]\n"
    "  --high MESH         high poly, the surface whose AO is baked               [required]\n"
    "  --cage MESH         explicit cage with the low poly's topology (same vertex order and\n"
    "                      triangles, exported from the same mesh, pushed outward); rays go\n"
    "                      from the cage through the low poly; a warning names cage vertices\n"
    "                      that do not lie outside the low poly                   [none]\n"
    "  --out DIR           output directory                                       [required]\n"
    "\n"
    "bake:\n"
    "  --size N | WxH      texture size in texels                                 [2048]\n"
    "  --samples N         AO rays per texel, cosine-weighted around the high poly's shading\n"
    "                      normal; a direction below the triangle's own plane is reflected\n"
    "                      above it (not counted as occluded)                     [64]\n"
    "  --ao-distance D     occluder search distance in scene units, 0 = unlimited\n"
    "                                                   [10% of the high poly's bbox diagonal]\n"
    "  --ray-front D       projection search outward along the averaged normal (unused with\n"
    "                      --cage); the hit nearest to the low poly wins\n"
    "                                                   [5% of the low poly's bbox diagonal]\n"
    "  --ray-back D        projection search inward (and beyond the low poly with --cage)\n"
    "                                                   [5% of the low poly's bbox diagonal]\n"
    "  --supersample K     K x K sub-texel positions, each projected on its own; the AO rays\n"
    "                      are spread over them (samples / K^2 each, the remainder to the first,\n"
    "                      at least 1 each), not multiplied                       [1]\n"
    "  --padding N | inf   texels of dilation into the gutter; inf fills every empty texel;\n"
    "                      0 = none                                               [16]\n"
    "  --seed S            random stream key (0..2^64-1); same seed, same bits    [0]\n"
    "  --threads N         worker threads; results do not depend on it            [all cores]\n"
    "  --tile-size N       texels per tile side; results do not depend on it      [64]\n"
    "  --floor             add a ground plane at the high poly's lowest y as an AO occluder\n"
    "  --backface RULE     projection hits on high-poly faces turned away from the low poly\n"
    "                      (an inside-out high poly): flip = bake them with the hemisphere\n"
    "                      turned towards the low poly's side, and prefer a front face when the\n"
    "                      two search rays disagree; ignore = skip them (rays go on to a front\n"
    "                      face or miss); keep = bake them as they are. Counted in report.json;\n"
    "                      above 5% of hits a warning says the high poly looks inside out [flip]\n"
    "  --uv-wrap MODE      UVs outside [0, 1]: repeat = each triangle is moved by the integer\n"
    "                      UV tile its centroid lies in (a REPEAT sampler's view); clip = only\n"
    "                      [0, 1] bakes. What still leaves [0, 1] is clipped and counted [repeat]\n"
    "\n"
    "channels (constants in [0, 1]):\n"
    "  --metallic V        R of the mask map, B of the ORM map                    [0.5]\n"
    "  --ao V              a constant instead of baking AO: then no AO rays      [baked]\n"
    "  --detail-mask V     B of the mask map                                      [0.5]\n"
    "  --smoothness V      A of the mask map; the ORM map's G is 1 - V            [0.5]\n"
    "\n"
    "output:\n"
    "  --depth 8|16        bits per channel of mask.png and orm.png                [8]\n"
    "  --no-dither         plain rounding for 8-bit output; by default 8-bit output is\n"
    "                      dithered (deterministic, keyed by --seed) so AO does not band\n"
    "  --channels-exr      also write ao.exr, coverage.exr, miss.exr (float)\n"
    "  --glb               write model.glb instead of model.gltf + model.bin\n"
    "  --force             replace files in DIR that no earlier bake wrote (without it, only\n"
    "                      files listed by DIR/report.json and unchanged since are replaced);\n"
    "                      an input, or a file an input references, is never overwritten\n"
    "  --progress=MODE     tty (bar on stderr), json (one JSON line per update on stderr),\n"
    "                      none, or auto (tty when stderr is a terminal)          [auto]\n"
    "  --quiet             no progress and no summary line\n"
    "  --help              this text\n"
    "\n"
    "exit codes: 0 ok, 1 failed, 2 usage (or an output would overwrite an input or a file it\n"
    "references), 3 invalid input, 4 output not writable (or exists without --force)\n";

typedef struct bake_args {
    const char *low, *high, *cage, *out;
    mb_bake_options opts;
    float constants[MB_CH_COUNT];     /* --metallic, --ao, ... when constant_given */
    int constant_given[MB_CH_COUNT];
    int channels_exr, glb, quiet, no_dither, depth, force;
    mb_progress_mode progress;
} bake_args;

/* Parses "N" or "WxH". */
static int parse_size(const char *text, int *w, int *h)
{
    long a, b;
    const char *x = strchr(text, 'x');
    if (!x)
        x = strchr(text, 'X');
    if (!x) {
        if (!mb_cli_parse_int(text, 1, 65536, &a))
            return 0;
        *w = *h = (int)a;
        return 1;
    }
    char first[32];
    size_t n = (size_t)(x - text);
    if (n == 0 || n >= sizeof first)
        return 0;
    memcpy(first, text, n);
    first[n] = 0;
    if (!mb_cli_parse_int(first, 1, 65536, &a) || !mb_cli_parse_int(x + 1, 1, 65536, &b))
        return 0;
    *w = (int)a;
    *h = (int)b;
    return 1;
}

static int parse_u64(const char *text, uint64_t *out)
{
    char *end = NULL;
    errno = 0;
    /* Decimal (a leading 0 is not octal: "08" is 8) or 0x hex; strtoull would skip spaces and
     * wrap a sign, so the text must start with a digit. */
    if (!(*text >= '0' && *text <= '9'))
        return 0;
    int hex = text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
    unsigned long long v = strtoull(text, &end, hex ? 16 : 10);
    if (errno || *end)
        return 0;
    *out = (uint64_t)v;
    return 1;
}

static int parse_distance(const char *text, double *out)
{
    return mb_cli_parse_double(text, out) && *out >= 0;
}

static int parse_unit(const char *text, float *out)
{
    double v;
    if (!mb_cli_parse_double(text, &v) || v < 0 || v > 1)
        return 0;
    *out = (float)v;
    return 1;
}

/* Parses argv into *a; returns 0 to go on, or an exit code (help printed: 0, usage: 2). */
static int parse_args(int argc, char **argv, bake_args *a)
{
    memset(a, 0, sizeof *a);
    a->progress = MB_PROGRESS_AUTO;
    for (int i = 1; i < argc; ++i) {
        char *arg = argv[i];
        if (strncmp(arg, "--", 2) != 0)
            return mb_cli_usage_error(CMD, "unexpected argument '%s'", arg);
        /* Both "--opt value" and "--opt=value". */
        char name[64];
        const char *value = NULL;
        const char *eq = strchr(arg, '=');
        size_t len = eq ? (size_t)(eq - arg) : strlen(arg);
        if (len >= sizeof name)
            return mb_cli_usage_error(CMD, "unknown option '%s'", arg);
        memcpy(name, arg, len);
        name[len] = 0;
        if (eq)
            value = eq + 1;

        static const char *const flags[] = {"--help", "-h", "--floor", "--quiet", "--channels-exr", "--glb", "--no-dither", "--force"};
        int is_flag = 0;
        for (size_t f = 0; f < sizeof flags / sizeof flags[0]; ++f)
            is_flag |= !strcmp(name, flags[f]);
        if (is_flag) {
            if (value)
                return mb_cli_usage_error(CMD, "%s takes no value", name);
            if (!strcmp(name, "--help")) {
                fputs(usage_text, stdout);
                return -1;
            }
            if (!strcmp(name, "--floor"))
                a->opts.floor = 1;
            else if (!strcmp(name, "--quiet"))
                a->quiet = 1;
            else if (!strcmp(name, "--channels-exr"))
                a->channels_exr = 1;
            else if (!strcmp(name, "--glb"))
                a->glb = 1;
            else if (!strcmp(name, "--no-dither"))
                a->no_dither = 1;
            else if (!strcmp(name, "--force"))
                a->force = 1;
            continue;
        }
        if (!value) {
            if (i + 1 >= argc)
                return mb_cli_usage_error(CMD, "%s needs a value", name);
            value = argv[++i];
        }
        long n;
        double d;
        mb_bake_options *o = &a->opts;
        if (!strcmp(name, "--low"))
            a->low = value;
        else if (!strcmp(name, "--high"))
            a->high = value;
        else if (!strcmp(name, "--cage"))
            a->cage = value;
        else if (!strcmp(name, "--out"))
            a->out = value;
        else if (!strcmp(name, "--size")) {
            if (!parse_size(value, &o->width, &o->height))
                return mb_cli_usage_error(CMD, "--size: '%s' is not N or WxH (1..65536)", value);
        } else if (!strcmp(name, "--samples")) {
            if (!mb_cli_parse_int(value, 1, 1 << 20, &n))
                return mb_cli_usage_error(CMD, "--samples: '%s' is not a whole number in 1..%d", value, 1 << 20);
            o->samples = (int)n;
        } else if (!strcmp(name, "--ao-distance")) {
            if (!parse_distance(value, &d))
                return mb_cli_usage_error(CMD, "--ao-distance: '%s' is not a distance >= 0", value);
            o->ao_distance = d == 0 ? INFINITY : d; /* on the command line 0 means unlimited */
        } else if (!strcmp(name, "--ray-front") || !strcmp(name, "--ray-back")) {
            if (!parse_distance(value, &d) || d == 0)
                return mb_cli_usage_error(CMD, "%s: '%s' is not a distance > 0", name, value);
            if (!strcmp(name, "--ray-front"))
                o->ray_front = d;
            else
                o->ray_back = d;
        } else if (!strcmp(name, "--supersample")) {
            if (!mb_cli_parse_int(value, 1, 16, &n))
                return mb_cli_usage_error(CMD, "--supersample: '%s' is not a whole number in 1..16", value);
            o->supersample = (int)n;
        } else if (!strcmp(name, "--padding")) {
            if (!strcmp(value, "inf"))
                o->padding = MB_PADDING_INFINITE;
            else if (mb_cli_parse_int(value, 0, 65536, &n))
                o->padding = n == 0 ? MB_PADDING_NONE : (int)n;
            else
                return mb_cli_usage_error(CMD, "--padding: '%s' is not a whole number >= 0 or inf", value);
        } else if (!strcmp(name, "--seed")) {
            if (!parse_u64(value, &o->seed))
                return mb_cli_usage_error(CMD, "--seed: '%s' is not a whole number in 0..2^64-1", value);
        } else if (!strcmp(name, "--threads")) {
            if (!mb_cli_parse_int(value, 1, 1024, &n))
                return mb_cli_usage_error(CMD, "--threads: '%s' is not a whole number in 1..1024", value);
            o->threads = (int)n;
        } else if (!strcmp(name, "--tile-size")) {
            if (!mb_cli_parse_int(value, 1, 4096, &n))
                return mb_cli_usage_error(CMD, "--tile-size: '%s' is not a whole number in 1..4096", value);
            o->tile_size = (int)n;
        } else if (!strcmp(name, "--depth")) {
            if (strcmp(value, "8") && strcmp(value, "16"))
                return mb_cli_usage_error(CMD, "--depth: '%s' is not 8 or 16", value);
            a->depth = atoi(value);
        } else if (!strcmp(name, "--backface")) {
            static const char *const rules[] = {"flip", "ignore", "keep"}; /* mb_backface_mode order */
            size_t k = 0;
            while (k < 3 && strcmp(value, rules[k]))
                ++k;
            if (k == 3)
                return mb_cli_usage_error(CMD, "--backface: '%s' is not flip, ignore or keep", value);
            o->backface = (mb_backface_mode)k;
        } else if (!strcmp(name, "--uv-wrap")) {
            if (strcmp(value, "repeat") && strcmp(value, "clip"))
                return mb_cli_usage_error(CMD, "--uv-wrap: '%s' is not repeat or clip", value);
            o->uv_wrap = strcmp(value, "repeat") ? MB_UV_WRAP_CLIP : MB_UV_WRAP_REPEAT;
        } else if (!strcmp(name, "--progress")) {
            if (!mb_progress_parse(value, &a->progress))
                return mb_cli_usage_error(CMD, "--progress: '%s' is not tty, json, none or auto", value);
        } else {
            static const struct { const char *name; mb_channel ch; } constants[] = {
                {"--metallic", MB_CH_METALLIC}, {"--ao", MB_CH_AO},
                {"--detail-mask", MB_CH_DETAIL_MASK}, {"--smoothness", MB_CH_SMOOTHNESS}};
            size_t c = 0;
            while (c < sizeof constants / sizeof constants[0] && strcmp(name, constants[c].name))
                ++c;
            if (c == sizeof constants / sizeof constants[0])
                return mb_cli_usage_error(CMD, "unknown option '%s'", name);
            mb_channel ch = constants[c].ch;
            if (!parse_unit(value, &a->constants[ch]))
                return mb_cli_usage_error(CMD, "%s: '%s' is not a number in [0, 1]", name, value);
            a->constant_given[ch] = 1;
        }
    }
    /* AO is the one baked channel: a constant AO leaves nothing to bake. */
    if (a->constant_given[MB_CH_AO]) {
        a->opts.signals_given = 1;
        a->opts.signals = 0;
    }
    if (!a->low)
        return mb_cli_usage_error(CMD, "--low is required");
    if (!a->high)
        return mb_cli_usage_error(CMD, "--high is required");
    if (!a->out)
        return mb_cli_usage_error(CMD, "--out is required");
    if (a->quiet)
        a->progress = MB_PROGRESS_NONE;
    return 0;
}

/* The outputs of one run, in DIR. */
enum { OUT_MASK, OUT_ORM, OUT_MODEL, OUT_MODEL_BIN, OUT_AO_EXR, OUT_COVERAGE_EXR, OUT_MISS_EXR,
       OUT_REPORT, OUT_COUNT };

typedef struct output_files {
    char path[OUT_COUNT][PATH_MAX];
    int wanted[OUT_COUNT];
} output_files;

static mb_result plan_outputs(const bake_args *a, output_files *f, mb_error *err)
{
    static const char *const names[OUT_COUNT] = {"mask.png", "orm.png", "model.gltf", "model.bin",
                                                 "ao.exr", "coverage.exr", "miss.exr", "report.json"};
    for (int i = 0; i < OUT_COUNT; ++i) {
        const char *name = i == OUT_MODEL && a->glb ? "model.glb" : names[i];
        if (snprintf(f->path[i], sizeof f->path[i], "%s/%s", a->out, name) >= (int)sizeof f->path[i])
            return mb_error_set(err, MB_ERR_OUTPUT, "%s: path too long", a->out);
        f->wanted[i] = 1;
    }
    f->wanted[OUT_MODEL_BIN] = !a->glb;
    f->wanted[OUT_AO_EXR] = f->wanted[OUT_COVERAGE_EXR] = f->wanted[OUT_MISS_EXR] = a->channels_exr;
    return MB_OK;
}

/* Creates DIR and any missing parents (mkdir -p) and checks that it is a writable directory.
 * A component that exists but is not a directory, or cannot be created, is named. */
static mb_result prepare_out_dir(const char *dir, mb_error *err)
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

/* Refuses outputs over the inputs or the files they reference, and (without --force) over
 * files no previous bake wrote: the rules of cli/output_guard.h. */
static mb_result check_overwrite(const bake_args *a, const output_files *f, mb_error *err)
{
    const char *inputs[3] = {a->low, a->high, a->cage}, *outputs[OUT_COUNT];
    size_t n = 0;
    for (int o = 0; o < OUT_COUNT; ++o)
        if (f->wanted[o])
            outputs[n++] = f->path[o];
    return mb_output_guard_check(inputs, 3, outputs, n, a->force, err);
}

/* One float plane (or bytes widened to floats) streamed to an EXR row by row. */
typedef struct plane_rows {
    const float *plane;
    const uint8_t *bytes;
    float constant;
    int width;
} plane_rows;

static void plane_row(void *user, int y, float *row)
{
    const plane_rows *p = user;
    size_t off = (size_t)y * (size_t)p->width;
    for (int x = 0; x < p->width; ++x)
        row[x] = p->plane ? p->plane[off + x] : p->bytes ? (float)p->bytes[off + x] : p->constant;
}

static mb_result write_exr(const char *path, plane_rows rows, int height, mb_error *err)
{
    mb_image_write_options wo = {MB_FORMAT_FLOAT, 1, 0};
    return mb_image_write_rows(path, rows.width, height, 1, plane_row, &rows, &wo, err);
}

/* The mask-map channels of this run: the baked AO plane, the constants given, the neutral
 * values elsewhere. sources[ch] names the signal of a baked channel, NULL for a constant. */
static void channel_set_of(const bake_args *a, const mb_bake_result *res, mb_channel_set *set,
                           const char *sources[MB_CH_COUNT])
{
    mb_channel_set_init(set, res->width, res->height);
    for (int ch = 0; ch < MB_CH_COUNT; ++ch) {
        sources[ch] = NULL;
        if (a->constant_given[ch])
            set->constants[ch] = a->constants[ch];
    }
    if (res->signals[MB_SIG_AO]) {
        set->planes[MB_CH_AO] = res->signals[MB_SIG_AO];
        sources[MB_CH_AO] = mb_signal_name(MB_SIG_AO);
    }
}

static mb_result write_outputs(const bake_args *a, const output_files *f, const mb_mesh *low,
                               const mb_bake_result *res, mb_error *err)
{
    mb_channel_set set;
    const char *sources[MB_CH_COUNT];
    channel_set_of(a, res, &set, sources);
    mb_image_write_options wo = {a->depth == 16 ? MB_FORMAT_U16 : MB_FORMAT_U8, a->no_dither,
                                 (uint32_t)(a->opts.seed ^ (a->opts.seed >> 32))};
    const char *layouts[2] = {"hdrp-mask", "gltf-orm"};
    for (int i = 0; i < 2; ++i) {
        const mb_layout *layout = mb_layout_find(layouts[i]);
        if (!layout)
            return mb_error_set(err, MB_ERR_FAILED, "layout '%s' missing from this build", layouts[i]);
        mb_result r = mb_layout_write(f->path[i == 0 ? OUT_MASK : OUT_ORM], layout, &set, &wo, err);
        if (r != MB_OK)
            return r;
    }
    mb_gltf_export_options go = {"orm.png", "mask.png", "maskbake", a->glb};
    mb_result r = mb_gltf_export(f->path[OUT_MODEL], low, &go, err);
    if (r != MB_OK)
        return r;
    if (a->channels_exr) {
        plane_rows ao = {set.planes[MB_CH_AO], NULL, set.constants[MB_CH_AO], res->width};
        plane_rows cov = {NULL, res->coverage, 0, res->width};
        plane_rows miss = {NULL, res->miss, 0, res->width};
        if ((r = write_exr(f->path[OUT_AO_EXR], ao, res->height, err)) != MB_OK ||
            (r = write_exr(f->path[OUT_COVERAGE_EXR], cov, res->height, err)) != MB_OK ||
            (r = write_exr(f->path[OUT_MISS_EXR], miss, res->height, err)) != MB_OK)
            return r;
    }
    return MB_OK;
}

/* mb_bake names its inputs by role ("low poly: ...", "cage: ..."): add the file, so the one
 * line names it as every error of this command does. */
static void name_inputs(const bake_args *a, mb_error *err)
{
    const struct { const char *role, *path; } inputs[3] = {
        {"low poly", a->low}, {"high poly", a->high}, {"cage", a->cage}};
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

/* Warnings on stderr (also with --quiet) about a bake that ran but may not be what was meant. */
static void warn_about(const bake_args *a, const mb_bake_stats *st, const mb_mesh *low)
{
    if (st->projection_hits && (double)st->backface_hits > BACKFACE_WARN_FRACTION * (double)st->projection_hits)
        fprintf(stderr,
                "maskbake " CMD ": warning: %s: %llu of %llu projection hits (%.1f%%) met high-poly faces "
                "turned away from the low poly: the high poly looks inside out (reversed winding or "
                "normals); they were %s (--backface)\n",
                a->high, (unsigned long long)st->backface_hits, (unsigned long long)st->projection_hits,
                100.0 * (double)st->backface_hits / (double)st->projection_hits,
                st->backface == MB_BACKFACE_FLIP ? "baked facing the low poly"
                : st->backface == MB_BACKFACE_IGNORE ? "skipped" : "baked as they are");
    if (a->cage && st->cage_vertices_not_enclosing)
        fprintf(stderr,
                "maskbake " CMD ": warning: %s: %llu of %zu cage vertices lie on or under the low poly (zero "
                "or negative offset along its normal): a cage must enclose the low poly, or its rays "
                "start inside the surface and miss\n",
                a->cage, (unsigned long long)st->cage_vertices_not_enclosing, low->vertex_count);
    if (st->uv_clipped_triangles)
        fprintf(stderr,
                "maskbake " CMD ": warning: %s: %llu of %zu triangles reach outside the UV square%s and "
                "were clipped (--uv-wrap)\n",
                a->low, (unsigned long long)st->uv_clipped_triangles, low->triangle_count,
                st->uv_wrap == MB_UV_WRAP_REPEAT ? " even after moving them into their UV tile" : "");
}

static mb_result load_mesh(const char *path, int require_uvs, int threads, mb_mesh *m, mb_error *err)
{
    mb_load_options lo = {.require_uvs = require_uvs, .threads = threads};
    return mb_mesh_load(path, &lo, m, err);
}

int mb_cmd_bake(int argc, char **argv)
{
    double t_start = mb_seconds_now();
    bake_args a;
    int code = parse_args(argc, argv, &a);
    if (code == -1)
        return 0;
    if (code)
        return code;

    mb_error err = {{0}};
    mb_result r;
    output_files files;
    if ((r = plan_outputs(&a, &files, &err)) != MB_OK || (r = check_overwrite(&a, &files, &err)) != MB_OK ||
        (r = prepare_out_dir(a.out, &err)) != MB_OK)
        return mb_cli_fail(CMD, r, &err);

    mb_progress progress;
    mb_progress_init(&progress, a.progress, stderr);
    a.opts.progress = mb_progress_update;
    a.opts.progress_user = &progress;

    /* Load. The high poly is only read when some channel needs it (a constant AO skips it). */
    mb_mesh low = {0}, high = {0}, cage = {0};
    mb_bake_result res;
    memset(&res, 0, sizeof res);
    double t0 = mb_seconds_now();
    mb_progress_update(&progress, "load", 0, 0);
    if ((r = load_mesh(a.low, 1, a.opts.threads, &low, &err)) != MB_OK)
        goto done;
    mb_bake_plan plan;
    if ((r = mb_bake_plan_passes(NULL, &a.opts, &plan, &err)) != MB_OK)
        goto done;
    if (plan.needs_high) {
        if ((r = load_mesh(a.high, 0, a.opts.threads, &high, &err)) != MB_OK)
            goto done;
        free(high.uvs); /* only the low poly's atlas is read: 24 bytes a triangle back before the BVH build */
        high.uvs = NULL;
    } else if (access(a.high, R_OK) != 0) {
        r = mb_error_set(&err, MB_ERR_INPUT, "%s: cannot read: %s", a.high, strerror(errno));
        goto done;
    }
    if (a.cage) {
        if ((r = load_mesh(a.cage, 0, a.opts.threads, &cage, &err)) != MB_OK)
            goto done;
        a.opts.cage = &cage; /* mb_bake checks it against the low poly */
    }
    double seconds_load = mb_seconds_now() - t0;
    mb_progress_update(&progress, "load", 1, seconds_load);

    if ((r = mb_bake(&low, high.triangle_count ? &high : NULL, &a.opts, &res, &err)) != MB_OK) {
        name_inputs(&a, &err);
        goto done;
    }
    mb_mesh_free(&high); /* the write step needs only the low poly: return the memory */
    warn_about(&a, &res.stats, &low);

    t0 = mb_seconds_now();
    mb_progress_update(&progress, "write", 0, 0);
    if ((r = write_outputs(&a, &files, &low, &res, &err)) != MB_OK)
        goto done;
    double seconds_write = mb_seconds_now() - t0;

    const char *written[OUT_COUNT];
    int n_written = 0;
    for (int o = 0; o < OUT_COUNT; ++o)
        if (files.wanted[o])
            written[n_written++] = files.path[o];
    mb_channel_set set;
    const char *sources[MB_CH_COUNT];
    channel_set_of(&a, &res, &set, sources);
    mb_report report = {&res.stats, &a.opts, &set, sources, a.low, a.high, a.cage, written, n_written,
                        seconds_load, seconds_write, mb_seconds_now() - t_start, mb_peak_rss_bytes()};
    if ((r = mb_report_write(files.path[OUT_REPORT], &report, &err)) != MB_OK)
        goto done;
    mb_progress_update(&progress, "write", 1, mb_seconds_now() - t0);
    mb_progress_finish(&progress);
    if (!a.quiet)
        printf("maskbake bake: %dx%d, %llu of %llu texels covered, %llu missed, %.2f Mrays in %.2f s -> %s\n",
               res.width, res.height, (unsigned long long)res.stats.covered_texels,
               (unsigned long long)res.stats.texels, (unsigned long long)res.stats.miss_texels,
               (double)(res.stats.rays_ao + res.stats.rays_projection) * 1e-6,
               mb_seconds_now() - t_start, a.out);

done:
    mb_progress_finish(&progress);
    mb_bake_result_free(&res);
    mb_mesh_free(&low);
    mb_mesh_free(&high);
    mb_mesh_free(&cage);
    return r == MB_OK ? 0 : mb_cli_fail(CMD, r, &err);
}
