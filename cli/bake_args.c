/* bake_args.c - the option table of `maskbake bake` and `maskbake plan`, and everything that
 * reads it: the flag parser, the job-value setter (cli/job.c walks the JSON), the output list
 * and --help. Values are parsed from text in one place; a job value is checked for its JSON
 * type, then turned into the same text a flag would carry. */
#define _XOPEN_SOURCE 700
#include "cli/bake_args.h"
#include "cli/bake_job.h"
#include "cli/cli.h"

#include "maskbake/image.h"
#include "maskbake/output.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

typedef enum bake_type {
    T_PATH,          /* a bake_path */
    T_NAME,          /* a name or index into a char[BAKE_NAME_MAX] */
    T_TEXT,          /* a text into a char[BAKE_TEXT_MAX] */
    T_UDIM_NAME,     /* a --udim-name pattern (maskbake.h, bake/udim.c) into a char[BAKE_NAME_MAX] */
    T_SIZE,          /* N or WxH into opts.width, opts.height */
    T_INT,           /* an int in [min, max] */
    T_POW2,          /* a power of two in [min, max] */
    T_AO_DISTANCE,   /* a double >= 0; 0 means unlimited */
    T_RAY,           /* a double > 0 */
    T_PADDING,       /* N or inf */
    T_SEED,          /* a uint64_t, decimal or 0x hex */
    T_FLAG,          /* an int set to 1 (a flag) or true/false (a job) */
    T_SOURCE,        /* the source of channel `field` */
    T_DETAIL_NORMAL, /* the detail map's normal: both normal channels */
    T_UNIT,          /* a double in [0, 1] */
    T_OPEN_UNIT,     /* a double in (0, 1) */
    T_CHOICE,        /* an enum: min + the index of the text among the option's arg, "a|b|c" */
    T_OUTPUTS,       /* the output list */
    T_LAYOUT,        /* one more built-in map on top of the output list */
    T_DEPTH,         /* 8 or 16 */
    T_PROGRESS,      /* an mb_progress_mode */
    T_SHARD,         /* K/N into opts.shard_index, opts.shard_count */
    T_RANGE,         /* MIN,MAX into opts.height_min, height_max (min < max, finite) */
    T_JOB,           /* the job file (flags only) */
    T_HELP           /* --help (flags only) */
} bake_type;

/* Where an option is accepted. */
enum { W_BAKE = 1, W_PLAN = 2, W_JOB = 4, W_CHANNELS = 8 };
#define W_ALL (W_BAKE | W_PLAN | W_JOB)

struct bake_option {
    const char *name;     /* the flag without "--"; the job key is this with '-' -> '_' */
    bake_type type;
    size_t field;         /* offsetof(bake_args, ...), or the mb_channel of a T_SOURCE */
    long min, max;        /* T_INT range */
    unsigned where;
    const char *arg;      /* the value's name in --help; NULL for flags */
    const char *help;     /* '\n' starts a continuation line */
    const char *section;  /* a --help heading printed before this option, or NULL */
};

#define F(member) offsetof(bake_args, member)

static const bake_option options[] = {
    {"low", T_PATH, F(low), 0, 0, W_ALL, "MESH", "low poly with UVs (OBJ, PLY, OFF, STL, glTF, GLB)  [required]", "inputs"},
    {"high", T_PATH, F(high), 0, 0, W_ALL, "MESH",
     "high poly, the surface the signals are baked from; needed when\na source reads it (the plan says)", NULL},
    {"cage", T_PATH, F(cage), 0, 0, W_ALL, "MESH",
     "explicit cage with the low poly's topology (same vertex order and\ntriangles, exported from the same mesh, "
     "pushed outward); rays go\nfrom the cage through the low poly; a warning names cage vertices\nthat do not lie "
     "outside the low poly                           [none]", NULL},
    {"out", T_PATH, F(out), 0, 0, W_ALL, "DIR", "output directory                            [required by bake]", NULL},
    {"job", T_JOB, 0, 0, 0, W_BAKE | W_PLAN, "FILE",
     "a job file (JSON) with any of these settings; flags override it,\nand its relative paths resolve "
     "against its folder", NULL},
    {"size", T_SIZE, 0, 0, 0, W_ALL, "N | WxH",
     "texture size in texels, at most 65536 a side and 2^31 in all    [2048]", "bake"},
    {"quality", T_CHOICE, F(quality), BAKE_QUALITY_DRAFT, 0, W_ALL, "draft|production|reference",
     "a preset of the AO sampling: draft = 16 samples; production = 256\nsamples over 2 x 2 sub-texel "
     "positions; reference = 4096 samples\nover 4 x 4 (all sobol); explicit --samples, --supersample,\n"
     "--sampler or --ao-error override it              [none: 64 samples]", NULL},
    {"samples", T_INT, F(opts.samples), 1, 1 << 20, W_ALL, "N",
     "AO rays per texel, cosine-weighted around the high poly's shading\nnormal; a direction below the "
     "triangle's own plane is reflected\nabove it (not counted as occluded)         [64]", NULL},
    {"sampler", T_CHOICE, F(opts.sampler), MB_SAMPLER_RANDOM, 0, W_ALL, "random|stratified|sobol",
     "where a texel's AO rays go: sobol (Owen-scrambled Sobol points,\nscrambled per texel), stratified (jittered "
     "grid), random\n(independent points)                                   [sobol]", NULL},
    {"ao-error", T_OPEN_UNIT, F(opts.ao_error), 0, 0, W_ALL, "E",
     "adaptive sampling: each texel traces --samples-min rays, then\ndoubles until its AO's error bound is at most E "
     "(a 95%\ninterval where its rays disagree; for sobol 1/rays where all agree)\n(or --samples-max); replaces "
     "--samples          [off: fixed count]", NULL},
    {"samples-min", T_POW2, F(opts.samples_min), 8, 1 << 20, W_ALL, "N",
     "first batch of --ao-error, a power of two >= 8         [16]", NULL},
    {"samples-max", T_POW2, F(opts.samples_max), 8, 1 << 20, W_ALL, "N",
     "cap of --ao-error, a power of two                      [1024]", NULL},
    {"ao-distance", T_AO_DISTANCE, F(opts.ao_distance), 0, 0, W_ALL, "D",
     "occluder search distance in scene units, 0 = unlimited\n                          [10% of the high "
     "poly's bbox diagonal]", NULL},
    {"ray-front", T_RAY, F(opts.ray_front), 0, 0, W_ALL, "D",
     "projection search outward along the averaged normal (unused with\n--cage); the hit nearest to the low "
     "poly wins\n                           [5% of the low poly's bbox diagonal]", NULL},
    {"ray-back", T_RAY, F(opts.ray_back), 0, 0, W_ALL, "D",
     "projection search inward (and beyond the low poly with --cage)\n                           [5% of the "
     "low poly's bbox diagonal]", NULL},
    {"supersample", T_INT, F(opts.supersample), 1, 16, W_ALL, "K",
     "K x K sub-texel positions, each projected on its own; the AO rays\nare spread over them (samples / K^2 "
     "each, the remainder to the first,\nat least 1 each), not multiplied        [1]", NULL},
    {"footprint-samples", T_INT, F(opts.footprint_samples), 1, 4096, W_ALL, "N",
     "positions per texel of the texel footprint; given, every averaged\nsignal (normal, curvature, colours, "
     "materials, object normal,\nposition, height) is the mean over its hits; not given, only\nnormal-variance "
     "reads it, the others the K x K positions; powers of two\nstratify best   [normal-variance only: 16, 1024 where they spread]", NULL},
    {"padding", T_PADDING, F(opts.padding), 0, 0, W_ALL, "N | inf",
     "texels of dilation into the gutter; inf fills every empty texel;\n0 = none                    [16]", NULL},
    {"seed", T_SEED, F(opts.seed), 0, 0, W_ALL, "S", "random stream key (0..2^64-1); same seed, same bits  [0]",
     NULL},
    {"threads", T_INT, F(opts.threads), 1, 1024, W_ALL, "N",
     "worker threads; results do not depend on it         [all cores]", NULL},
    {"tile-size", T_INT, F(opts.tile_size), 1, 4096, W_ALL, "N",
     "texels per tile side; results do not depend on it      [64]", NULL},
    {"floor", T_FLAG, F(opts.floor), 0, 0, W_ALL, NULL, "add a ground plane at the high poly's lowest y as an AO occluder",
     NULL},
    {"backface", T_CHOICE, F(opts.backface), 0, 0, W_ALL, "flip|ignore|keep|auto",
     "projection hits on high-poly faces turned away from the low poly:\nflip = bake them with the hemisphere turned "
     "towards the low poly's\nside, and prefer a front face when the hits outside and inside\ndisagree (an inside-out "
     "export, open or closed, bakes like the\nright one); ignore = skip them (rays go on to a front face or miss);\n"
     "keep = bake them as they are (Blender's cage bake); auto = keep,\nbut turn the high poly's closed parts that face "
     "inward (negative\nenclosed volume) the right way and flip hits from inside a closed\npart. Counted in report.json; "
     "above 5% of hits a warning says so [flip]", NULL},
    {"projection", T_CHOICE, F(opts.projection), 0, 0, W_ALL, "cage-first|nearest",
     "which hit of the search between --ray-front outside and --ray-back\ninside the low poly wins: cage-first = the "
     "first one met coming in\nfrom --ray-front outside, as a cage pushed out by it (Blender's cage\nextrusion, "
     "Marmoset's cage): an outer shell wins over what it encloses;\nnearest = the one nearest the low-poly surface, "
     "either side. With\n--cage its first hit wins [cage-first]",
     NULL},
    {"bvh", T_CHOICE, F(opts.bvh), 0, 0, W_ALL, "medium|low|high",
     "how Embree builds the high poly's BVH: low builds in about half the\ntime and traces 5-17% "
     "slower, so it is faster in all up\nto a few AO rays a high-poly triangle (small maps of big sculpts);\n"
     "high is no faster than medium here. Same results but for rounding\nwhere a projection ray meets a shared "
     "edge                   [medium]", NULL},
    {"uv-wrap", T_CHOICE, F(opts.uv_wrap), 0, 0, W_ALL, "repeat|clip",
     "UVs outside [0, 1]: repeat = each triangle is moved by the integer\nUV tile its centroid lies in (a REPEAT "
     "sampler's view); clip = only\n[0, 1] bakes. What still leaves [0, 1] is clipped and counted [repeat]", NULL},
    {"denoise", T_CHOICE, F(opts.denoise), 0, 0, W_ALL, "off|on",
     "filter the AO, the bent normal and thickness in texel space before\npadding: an edge-avoiding a-trous filter "
     "weighted by each texel's own\nray variance, the hit normals and positions; never across UV islands,\nseams "
     "or folds. Not with --shard                               [off]", NULL},
    {"shard", T_SHARD, 0, 0, 0, W_BAKE | W_JOB, "K/N",
     "bake only tile set K of N (tile t is in set t mod N + 1) and write\nDIR/part-K-of-N.exr + .json for "
     "maskbake merge, not the outputs    [off]", NULL},
    {"uv-set", T_INT, F(uv_set), 0, 255, W_ALL, "N",
     "the low poly's (and cage's) UV set to bake onto: glTF TEXCOORD_N,\ne.g. 1 for a lightmap set; the exported "
     "glTF keeps sets 0..N and its\ntextures use texCoord N                          [0]", NULL},
    {"material", T_NAME, F(material), 0, 0, W_ALL, "NAME|INDEX",
     "bake only the low poly's triangles of this material (a name, or its\nindex in `maskbake info`); the maps "
     "and the exported glTF hold\nthose triangles                                   [all]", NULL},
    {"per-material", T_FLAG, F(per_material), 0, 0, W_ALL, NULL,
     "one set of maps per low-poly material (mask_NAME.png, orm_NAME.png,\n...; NAME the material's name made "
     "a safe file stem), each baked\nfrom that material's triangles alone, and one glTF keeping every\nmaterial, "
     "each pointing at its own maps; not with --material or\n--shard", NULL},
    {"groups", T_CHOICE, F(groups), 0, 0, W_ALL, "off|name",
     "bake groups: name = each low-poly part (OBJ o/g, glTF node, else\nmesh name) is baked from the high-poly "
     "parts of its name alone\n(NAME_low from NAME_high, see --low-suffixes); a low part with no\nhigh part is exit "
     "3; high parts matching no low part only occlude\n(--ao-scope all); not with --per-material, --udim or --shard\n                                                      [off]",
     NULL},
    {"ao-scope", T_CHOICE, F(ao_scope), 0, 0, W_ALL, "all|group",
     "what a group's AO sees: all = the whole high poly, so parts shadow\neach other; group = its own high parts, "
     "as a bake of that group\nalone                                                 [all]", NULL},
    {"low-suffixes", T_NAME, F(low_suffixes), 0, 0, W_ALL, "LIST",
     "suffixes a low part's name may end with, comma-separated, case\nignored                              "
     "[_low,_lo,_lp]", NULL},
    {"high-suffixes", T_NAME, F(high_suffixes), 0, 0, W_ALL, "LIST",
     "suffixes a high part's name may end with            [_high,_hi,_hp]", NULL},
    {"group-pairs", T_TEXT, F(group_pairs), 0, 0, W_ALL, "LOW=HIGH,...",
     "explicit groups: low part LOW baked from high part HIGH (whole\nnames, case ignored), before the suffixes "
     "match        [none]", NULL},
    {"udim", T_FLAG, F(udim), 0, 0, W_ALL, NULL,
     "one set of maps per UDIM tile the low poly's UVs use (1001 + u's\ncolumn + 10 x v's row, v up; a triangle's "
     "UV centroid decides):\nmask.1001.png, ...; each tile's triangles baked moved into [0, 1],\none glTF "
     "material per tile; with --per-material mask_NAME.1001.png;\nnot with --shard or --uv-wrap clip; off "
     "unless given", NULL},
    {"udim-name", T_UDIM_NAME, F(udim_name), 0, 0, W_ALL, "PATTERN",
     "with --udim, what goes before each file's extension: <UDIM> is the\ntile, <U> and <V> its column and row "
     "from 1 (_u<U>_v<V>: mask_u1_v1.png)\n                                             [.<UDIM>]", NULL},
    {"max-miss", T_UNIT, F(max_miss), 0, 0, W_BAKE | W_JOB, "F",
     "fraction of covered texels whose projection may miss the high poly\nbefore the bake fails (exit 1) "
     "naming the likely cause        [0.5]", NULL},
    {"metallic", T_SOURCE, MB_CH_METALLIC, 0, 0, W_ALL | W_CHANNELS, "SRC",
     "R of the mask map, B of the ORM map                  [0.5]", "channels (SRC: a source, see below)"},
    {"ao", T_SOURCE, MB_CH_AO, 0, 0, W_ALL | W_CHANNELS, "SRC",
     "G of the mask map, R of the ORM map; a constant traces no AO rays  [ao]", NULL},
    {"detail-mask", T_SOURCE, MB_CH_DETAIL_MASK, 0, 0, W_ALL | W_CHANNELS, "SRC", "B of the mask map       [0.5]",
     NULL},
    {"smoothness", T_SOURCE, MB_CH_SMOOTHNESS, 0, 0, W_ALL | W_CHANNELS, "SRC",
     "A of the mask map; the ORM map's G is 1 - it; here normal-variance\nmeans the base smoothness with the "
     "normals' spread folded in   [0.5]", NULL},
    {"detail-albedo", T_SOURCE, MB_CH_ALBEDO_DESATURATED, 0, 0, W_ALL | W_CHANNELS, "SRC",
     "R of the detail map (desaturated albedo)             [0.5]", NULL},
    {"detail-smoothness", T_SOURCE, MB_CH_DETAIL_SMOOTHNESS, 0, 0, W_ALL | W_CHANNELS, "SRC",
     "B of the detail map (smoothness variation, 0.5 neutral)  [0.5]", NULL},
    {"detail-normal", T_DETAIL_NORMAL, 0, 0, 0, W_ALL | W_CHANNELS, "SRC",
     "A (X) and G (Y) of the detail map: 'normal' (the baked normal), a\nnormal-map image (X from R, Y from "
     "G) or a constant      [normal]", NULL},
    {"base-smoothness", T_UNIT, F(base_smoothness), 0, 0, W_ALL, "V",
     "the smoothness normal-variance starts from\n[1 - the high poly's material roughness, 0.5 without one]",
     NULL},
    {"normal-convention", T_CHOICE, F(normal_convention), 0, 0, W_ALL, "opengl|directx",
     "green of the normal maps: opengl (+Y, glTF, Unity, Blender) or\ndirectx (-Y)               [opengl]",
     NULL},
    {"bent-normal-space", T_CHOICE, F(opts.bent_normal_object), 0, 0, W_ALL, "tangent|object",
     "frame of the bent normal: tangent (the normal map's MikkTSpace\nframe) or object       [tangent]", NULL},
    {"thickness-distance", T_RAY, F(opts.thickness_distance), 0, 0, W_ALL, "D",
     "how far thickness rays look for the far side, scene units; thickness\n1 means D or more (report.json: "
     "ranges.thickness)\n                          [10% of the high poly's bbox diagonal]", NULL},
    {"height-range", T_RANGE, 0, 0, 0, W_ALL, "MIN,MAX",
     "height in scene units that the height map's 0 and 1 stand for\n(values beyond clamp); report.json: "
     "ranges.height   [the bake's own]", NULL},
    {"id-source", T_CHOICE, F(opts.id_source), MB_ID_DEFAULT, 0, W_ALL, "default|material|part|vertex-color",
     "what the id map tells apart in the high poly: its materials, its\nconnected parts, or its vertex-colour "
     "regions [material, else part]", NULL},
    {"outputs", T_OUTPUTS, 0, 0, 0, W_ALL, "LIST",
     "files to write, comma-separated: mask (mask.png), orm (orm.png),\nnormal (normal.png), detail "
     "(detail.png, hdrp-detail), ao (ao.exr,\nthe AO alone as floats: an AO-only bake traces no other pass),\n"
     "bent-normal, thickness, height (16-bit), object-normal, position\n(16-bit), id (bent_normal.png, ...), "
     "hdrp-lit (MaskMap, NormalMap,\nBentNormalMap, HeightMap, ThicknessMap, DetailMap .png), gltf (the\n"
     "model, its textures those of this list)  [mask,orm,normal,gltf]",
     "output"},
    {"layout", T_LAYOUT, 0, 0, 0, W_BAKE | W_PLAN, "NAME",
     "also write this layout's map, e.g. hdrp-detail (detail.png); repeatable", NULL},
    {"depth", T_DEPTH, F(depth), 0, 0, W_ALL, "8|16", "bits per channel of the PNG outputs             [8]", NULL},
    {"png-compression", T_INT, F(png_compression), 1, 9, W_ALL, "N",
     "zlib level of the PNG outputs: 1 = fastest to write, 9 = smallest;\nthe pixels are the same at every "
     "level                              [6]", NULL},
    {"no-dither", T_FLAG, F(no_dither), 0, 0, W_ALL, NULL,
     "plain rounding for 8-bit output; by default 8-bit output is\ndithered (deterministic, keyed by --seed) "
     "so gradients do not band", NULL},
    {"channels-exr", T_FLAG, F(channels_exr), 0, 0, W_ALL, NULL,
     "also write ao.exr, coverage.exr, miss.exr (float); with\n--ao-error also ao_rays.exr (rays per texel) and "
     "ao_error.exr\n(the half-width each texel reached)", NULL},
    {"preview", T_FLAG, F(preview), 0, 0, W_BAKE | W_JOB, NULL,
     "also write preview.png: every channel as a labelled tile, coverage\nwith the ray misses over the UV "
     "wireframe, and with --ao-error the\nrays-per-texel heat map (as maskbake preview draws it)", NULL},
    {"report-html", T_FLAG, F(report_html), 0, 0, W_BAKE | W_JOB, NULL,
     "also write report.html (and preview.png): report.json's figures, the\nsheet and a 3D view of the model "
     "with the maps; one file, opens\noffline", NULL},
    {"glb", T_FLAG, F(glb), 0, 0, W_ALL, NULL, "write model.glb instead of model.gltf + model.bin", NULL},
    {"force", T_FLAG, F(force), 0, 0, W_BAKE | W_JOB, NULL,
     "replace files in DIR that no earlier bake wrote (without it, only\nfiles listed by DIR/report.json and "
     "unchanged since are replaced);\nan input, or a file an input references, is never overwritten", NULL},
    {"progress", T_PROGRESS, F(progress), 0, 0, W_BAKE | W_JOB, "MODE",
     "tty (bar on stderr), json (one JSON line per update on stderr),\nnone, or auto (tty when stderr is a "
     "terminal)       [auto]", NULL},
    {"quiet", T_FLAG, F(quiet), 0, 0, W_BAKE | W_JOB, NULL, "no progress and no summary line", NULL},
    {"skip-unchanged", T_FLAG, F(skip_unchanged), 0, 0, W_BAKE, NULL,
     "bake nothing when DIR/stamp.json matches the inputs' contents and\nthe settings and every output it "
     "lists exists (exit 0)", NULL},
    {"json", T_FLAG, F(json), 0, 0, W_PLAN, NULL, "print the plan as one JSON object", NULL},
    {"help", T_HELP, 0, 0, 0, W_BAKE | W_PLAN, NULL, "this text", NULL},
};
#define OPTION_COUNT (sizeof options / sizeof options[0])

static unsigned command_bit(int command)
{
    return command == BAKE_CMD_PLAN ? W_PLAN : W_BAKE;
}

/* The job key of an option: the flag with underscores. */
static void job_key(const bake_option *o, char *key, size_t n)
{
    snprintf(key, n, "%s", o->name);
    for (char *p = key; *p; ++p)
        if (*p == '-')
            *p = '_';
}

const bake_option *bake_option_for_key(const char *key, int in_channels)
{
    for (size_t i = 0; i < OPTION_COUNT; ++i) {
        const bake_option *o = &options[i];
        if (!(o->where & W_JOB) || !!(o->where & W_CHANNELS) != !!in_channels)
            continue;
        char k[64];
        job_key(o, k, sizeof k);
        if (!strcmp(k, key))
            return o;
    }
    return NULL;
}

/* The job keys, built once for the process: batch jobs parse in parallel threads. */
static char job_keys_text[2][OPTION_COUNT + 2][32];
static const char *job_keys_list[2][OPTION_COUNT + 2];
static pthread_once_t job_keys_once = PTHREAD_ONCE_INIT;

static void job_keys_build(void)
{
    for (int in_channels = 0; in_channels < 2; ++in_channels) {
        int n = 0;
        for (size_t i = 0; i < OPTION_COUNT; ++i) {
            const bake_option *o = &options[i];
            if (!(o->where & W_JOB) || !!(o->where & W_CHANNELS) != !!in_channels)
                continue;
            job_key(o, job_keys_text[in_channels][n], sizeof job_keys_text[0][0]);
            job_keys_list[in_channels][n] = job_keys_text[in_channels][n];
            ++n;
        }
        if (!in_channels)
            job_keys_list[0][n++] = "channels";
        job_keys_list[in_channels][n] = NULL;
    }
}

const char *const *bake_job_keys(int in_channels)
{
    pthread_once(&job_keys_once, job_keys_build);
    return job_keys_list[!!in_channels];
}

/* ---------------------------------------------------------------- value parsers */

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int say(char *why, size_t n, const char *origin, const char *fmt, ...)
{
    char what[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    snprintf(why, n, "%s: %s", origin, what);
    return -1;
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

/* "N" or "WxH", each side 1..MB_BAKE_MAX_SIDE and MB_BAKE_MAX_TEXELS in all. */
static int parse_size(const char *text, int *w, int *h, const char *origin, char *why, size_t n)
{
    long a, b;
    const char *x = strchr(text, 'x');
    if (!x)
        x = strchr(text, 'X');
    char first[32];
    if (!x) {
        if (!mb_cli_parse_int(text, 1, MB_BAKE_MAX_SIDE, &a))
            return say(why, n, origin, "'%s' is not N or WxH with sides of 1..%d", text, MB_BAKE_MAX_SIDE);
        b = a;
    } else {
        size_t len = (size_t)(x - text);
        if (len == 0 || len >= sizeof first)
            return say(why, n, origin, "'%s' is not N or WxH with sides of 1..%d", text, MB_BAKE_MAX_SIDE);
        memcpy(first, text, len);
        first[len] = 0;
        if (!mb_cli_parse_int(first, 1, MB_BAKE_MAX_SIDE, &a) || !mb_cli_parse_int(x + 1, 1, MB_BAKE_MAX_SIDE, &b))
            return say(why, n, origin, "'%s' is not N or WxH with sides of 1..%d", text, MB_BAKE_MAX_SIDE);
    }
    const uint64_t texels = (uint64_t)a * (uint64_t)b;
    if (texels > MB_BAKE_MAX_TEXELS)
        return say(why, n, origin,
                   "%ld x %ld is %llu texels; a bake holds at most %llu (2^31) in all, e.g. 65536x32768 or "
                   "46340x46340", a, b, (unsigned long long)texels, (unsigned long long)MB_BAKE_MAX_TEXELS);
    *w = (int)a;
    *h = (int)b;
    return 0;
}

static char *join_path(const char *dir, const char *path)
{
    size_t dn = dir && *dir && path[0] != '/' ? strlen(dir) : 0, pn = strlen(path);
    char *s = malloc(dn + pn + 2);
    if (!s)
        return NULL;
    if (dn) {
        memcpy(s, dir, dn);
        if (dir[dn - 1] != '/')
            s[dn++] = '/';
    }
    memcpy(s + dn, path, pn + 1);
    return s;
}

static void set_origin(char *dst, const char *origin)
{
    snprintf(dst, BAKE_ORIGIN_MAX, "%s", origin);
}

/* Parses a source for channel ch; the error (with its position) names origin. */
static int parse_source(const char *text, mb_channel ch, const char *base_dir, const char *origin,
                        mb_source_expr *out, char *why, size_t n)
{
    mb_source_parse_options po = {ch == MB_CH_SMOOTHNESS, 0, base_dir};
    mb_error err = {{0}};
    mb_result r = mb_source_parse(text, &po, out, NULL, &err);
    if (r != MB_OK)
        return say(why, n, origin, "%s", err.message);
    return 0;
}

/* The detail map's normal: "normal" (the baked one), a constant, or a normal-map image. */
static int apply_detail_normal(bake_args *a, const char *text, const char *base_dir, const char *origin,
                               char *why, size_t n)
{
    mb_source_expr x, y;
    mb_error err = {{0}};
    const char *t = text;
    while (isspace((unsigned char)*t))
        ++t;
    size_t len = strlen(t);
    while (len && isspace((unsigned char)t[len - 1]))
        --len;
    if (len == 6 && !memcmp(t, "normal", 6)) {
        if (mb_source_from_signal(MB_SIG_NORMAL_X, &x, &err) != MB_OK)
            return say(why, n, origin, "%s", err.message);
        if (mb_source_from_signal(MB_SIG_NORMAL_Y, &y, &err) != MB_OK) {
            mb_source_free(&x);
            return say(why, n, origin, "%s", err.message);
        }
    } else {
        mb_source_expr e;
        if (parse_source(text, MB_CH_NORMAL_X, base_dir, origin, &e, why, n))
            return -1;
        float v;
        const int image = e.node_count == 1 && e.nodes[0].op == MB_SRC_IMAGE && e.images[0].channel < 0;
        mb_result r = MB_OK;
        if (mb_source_is_constant(&e, &v)) {
            x = e;
            r = mb_source_copy(&e, &y, &err);
        } else if (image) {
            if ((r = mb_source_from_image(e.images[0].path, 0, &x, &err)) == MB_OK)
                r = mb_source_from_image(e.images[0].path, 1, &y, &err);
            mb_source_free(&e);
        } else {
            mb_source_free(&e);
            return say(why, n, origin,
                       "'%s' is not 'normal', a constant or a normal-map image (one path, its X in R and Y in G)",
                       text);
        }
        if (r != MB_OK) {
            mb_source_free(&x);
            return say(why, n, origin, "%s", err.message);
        }
    }
    mb_channel_sources_set(&a->channels, MB_CH_NORMAL_X, &x);
    mb_channel_sources_set(&a->channels, MB_CH_NORMAL_Y, &y);
    set_origin(a->channel_origin[MB_CH_NORMAL_X], origin);
    set_origin(a->channel_origin[MB_CH_NORMAL_Y], origin);
    return 0;
}

void bake_args_reset_outputs(bake_args *a)
{
    for (int i = 0; i < a->output_count; ++i)
        mb_output_free(&a->outputs[i]);
    a->output_count = 0;
    a->want_gltf = 0;
    a->outputs_given = 1;
}

/* A new output slot named file (the layout to be filled in by the caller); NULL when full. */
static mb_output *new_output(bake_args *a, const char *file, const char *origin, char *why, size_t n)
{
    if (a->output_count == BAKE_MAX_OUTPUTS) {
        say(why, n, origin, "more than %d outputs", BAKE_MAX_OUTPUTS);
        return NULL;
    }
    mb_output *o = &a->outputs[a->output_count];
    memset(o, 0, sizeof *o);
    size_t len = strlen(file);
    if (!(o->name = malloc(len + 1))) {
        say(why, n, origin, "out of memory");
        return NULL;
    }
    memcpy(o->name, file, len + 1);
    set_origin(a->output_origin[a->output_count], origin);
    ++a->output_count;
    return o;
}

/* ao.exr, the AO alone as floats (`--outputs ao`, and --channels-exr's): once, however many
 * ask for it. Returns it, or NULL with *why set. */
static mb_output *add_ao_exr(bake_args *a, const char *origin, char *why, size_t n)
{
    for (int i = 0; i < a->output_count; ++i)
        if (!strcmp(a->outputs[i].name, "ao.exr"))
            return &a->outputs[i];
    mb_output *o = new_output(a, "ao.exr", origin, why, n);
    mb_error err = {{0}};
    if (o && mb_layout_parse("ao", &o->layout, &err) != MB_OK) {
        say(why, n, origin, "%s", err.message);
        return NULL;
    }
    if (o)
        o->write.format = MB_FORMAT_FLOAT;
    return o;
}

#define OUTPUT_NAMES                                                                                         \
    "mask, orm, normal, detail, bent-normal, thickness, height, object-normal, position, id, hdrp-lit, ao, gltf"

/* Built-in output `name` written as `file`. */
static int add_builtin_output(bake_args *a, const char *name, const char *file, const char *origin, char *why,
                              size_t n)
{
    mb_output *o = new_output(a, file, origin, why, n);
    mb_error err = {{0}};
    if (o && mb_output_builtin_init(name, o, &err) != MB_OK)
        return say(why, n, origin, "%s", err.message);
    return o ? 0 : -1;
}

/* "gltf", "ao", a built-in output or an output set's name into the list. */
static int add_named_output(bake_args *a, const char *name, const char *origin, char *why, size_t n)
{
    if (!strcmp(name, "gltf")) {
        a->want_gltf = 1;
        return 0;
    }
    if (!strcmp(name, "ao"))
        return add_ao_exr(a, origin, why, n) ? 0 : -1;
    int set_count;
    const mb_output_group_entry *set = mb_output_group(name, &set_count);
    for (int i = 0; i < set_count; ++i)
        if (add_builtin_output(a, set[i].output, set[i].file, origin, why, n))
            return -1;
    if (set)
        return 0;
    const char *file;
    if (!mb_output_builtin(name, NULL, &file)) {
        const char *const *names = mb_output_builtin_names();
        size_t count = 0;
        while (names[count])
            ++count;
        static const char *const model[] = {"gltf"}, *const ao_exr[] = {"ao"};
        const char *near = mb_closest_name(name, names, count);
        if (!near)
            near = mb_closest_name_within(name, model, 1, 1);
        if (!near)
            near = mb_closest_name_within(name, ao_exr, 1, 1);
        if (near)
            return say(why, n, origin, "unknown output '%s' (did you mean '%s'?)", name, near);
        return say(why, n, origin, "unknown output '%s' (%s)", name, OUTPUT_NAMES);
    }
    return add_builtin_output(a, name, file, origin, why, n);
}

static int apply_outputs_text(bake_args *a, const char *text, const char *origin, char *why, size_t n)
{
    bake_args_reset_outputs(a);
    const char *b = text;
    int any = 0;
    for (;;) {
        const char *e = strchr(b, ',');
        if (!e)
            e = b + strlen(b);
        while (b < e && isspace((unsigned char)*b))
            ++b;
        const char *t = e;
        while (t > b && isspace((unsigned char)t[-1]))
            --t;
        char name[64];
        if (t == b || (size_t)(t - b) >= sizeof name)
            return say(why, n, origin, "'%s' is not a comma-separated list of outputs (%s)", text, OUTPUT_NAMES);
        memcpy(name, b, (size_t)(t - b));
        name[t - b] = 0;
        if (add_named_output(a, name, origin, why, n))
            return -1;
        any = 1;
        if (!*e)
            break;
        b = e + 1;
    }
    return any ? 0 : say(why, n, origin, "no outputs given");
}

/* Applies one value given as text (a flag's value, or a job value turned into text). */
static int apply_text(const bake_option *o, bake_args *a, const char *text, const char *base_dir,
                      const char *origin, char *why, size_t n)
{
    void *field = (char *)a + o->field;
    long iv;
    double d;
    switch (o->type) {
    case T_PATH: {
        bake_path *p = field;
        if (!*text)
            return say(why, n, origin, "empty path");
        char *path = join_path(base_dir, text);
        if (!path)
            return say(why, n, origin, "out of memory");
        free(p->path);
        p->path = path;
        set_origin(p->origin, origin);
        return 0;
    }
    case T_NAME:
        if (!*text || strlen(text) >= BAKE_NAME_MAX)
            return say(why, n, origin, "a name of 1..%d characters", BAKE_NAME_MAX - 1);
        snprintf(field, BAKE_NAME_MAX, "%s", text);
        return 0;
    case T_TEXT:
        if (!*text || strlen(text) >= BAKE_TEXT_MAX)
            return say(why, n, origin, "a text of 1..%d characters", BAKE_TEXT_MAX - 1);
        snprintf(field, BAKE_TEXT_MAX, "%s", text);
        return 0;
    case T_UDIM_NAME: {
        char example[MB_UDIM_NAME_MAX], what[200];
        if (!mb_udim_name(text, MB_UDIM_FIRST, example, sizeof example, what, sizeof what))
            return say(why, n, origin, "%s", what);
        snprintf(field, BAKE_NAME_MAX, "%s", text);
        return 0;
    }
    case T_SIZE:
        return parse_size(text, &a->opts.width, &a->opts.height, origin, why, n);
    case T_INT:
        if (!mb_cli_parse_int(text, o->min, o->max, &iv))
            return say(why, n, origin, "'%s' is not a whole number in %ld..%ld", text, o->min, o->max);
        *(int *)field = (int)iv;
        return 0;
    case T_POW2:
        if (!mb_cli_parse_int(text, o->min, o->max, &iv) || (iv & (iv - 1)))
            return say(why, n, origin, "'%s' is not a power of two in %ld..%ld", text, o->min, o->max);
        *(int *)field = (int)iv;
        return 0;
    case T_AO_DISTANCE:
        if (!mb_cli_parse_double(text, &d) || d < 0)
            return say(why, n, origin, "'%s' is not a distance >= 0", text);
        *(double *)field = d == 0 ? INFINITY : d; /* 0 means unlimited */
        return 0;
    case T_RAY:
        if (!mb_cli_parse_double(text, &d) || !(d > 0))
            return say(why, n, origin, "'%s' is not a distance > 0", text);
        *(double *)field = d;
        return 0;
    case T_PADDING:
        if (!strcmp(text, "inf"))
            *(int *)field = MB_PADDING_INFINITE;
        else if (mb_cli_parse_int(text, 0, 65536, &iv))
            *(int *)field = iv == 0 ? MB_PADDING_NONE : (int)iv;
        else
            return say(why, n, origin, "'%s' is not a whole number >= 0 or inf", text);
        return 0;
    case T_SEED:
        if (!parse_u64(text, (uint64_t *)field))
            return say(why, n, origin, "'%s' is not a whole number in 0..2^64-1", text);
        return 0;
    case T_FLAG:
        *(int *)field = strcmp(text, "false") != 0;
        return 0;
    case T_SHARD: {
        long k, total;
        const char *slash = strchr(text, '/');
        char kt[32];
        if (!slash || (size_t)(slash - text) >= sizeof kt)
            return say(why, n, origin, "'%s' is not K/N", text);
        memcpy(kt, text, (size_t)(slash - text));
        kt[slash - text] = 0;
        if (!mb_cli_parse_int(slash + 1, 1, 65536, &total) || !mb_cli_parse_int(kt, 1, total, &k))
            return say(why, n, origin, "'%s' is not K/N with 1 <= K <= N <= 65536", text);
        a->opts.shard_index = (int)k;
        a->opts.shard_count = (int)total;
        return 0;
    }
    case T_RANGE: {
        const char *comma = strchr(text, ',');
        char lo_text[64];
        double lo, hi;
        if (!comma || (size_t)(comma - text) >= sizeof lo_text)
            return say(why, n, origin, "'%s' is not MIN,MAX", text);
        memcpy(lo_text, text, (size_t)(comma - text));
        lo_text[comma - text] = 0;
        if (!mb_cli_parse_double(lo_text, &lo) || !mb_cli_parse_double(comma + 1, &hi) || !isfinite(lo) ||
            !isfinite(hi) || !(lo < hi))
            return say(why, n, origin, "'%s' is not MIN,MAX with MIN < MAX", text);
        a->opts.height_range_given = 1;
        a->opts.height_min = lo;
        a->opts.height_max = hi;
        return 0;
    }
    case T_SOURCE: {
        const mb_channel ch = (mb_channel)o->field;
        mb_source_expr e;
        if (parse_source(text, ch, base_dir, origin, &e, why, n))
            return -1;
        mb_channel_sources_set(&a->channels, ch, &e);
        set_origin(a->channel_origin[ch], origin);
        return 0;
    }
    case T_DETAIL_NORMAL:
        return apply_detail_normal(a, text, base_dir, origin, why, n);
    case T_UNIT:
        if (!mb_cli_parse_double(text, &d) || d < 0 || d > 1)
            return say(why, n, origin, "'%s' is not a number in [0, 1]", text);
        *(double *)field = d;
        return 0;
    case T_OPEN_UNIT:
        if (!mb_cli_parse_double(text, &d) || !(d > 0 && d < 1))
            return say(why, n, origin, "'%s' is not a number in (0, 1)", text);
        *(double *)field = d;
        return 0;
    case T_CHOICE: {
        /* The choices are the option's value name, "first|second|...", in enum order. */
        const char *c = o->arg;
        for (int index = 0; *c; ++index) {
            const char *bar = strchr(c, '|');
            size_t len = bar ? (size_t)(bar - c) : strlen(c);
            if (strlen(text) == len && !strncmp(text, c, len)) {
                *(int *)field = (int)o->min + index;
                return 0;
            }
            c += len + (bar ? 1 : 0);
        }
        /* "a|b|c" -> "a, b or c" */
        char choices[160] = "";
        for (const char *b = o->arg; *b;) {
            const char *bar = strchr(b, '|');
            size_t len = bar ? (size_t)(bar - b) : strlen(b);
            size_t at = strlen(choices);
            snprintf(choices + at, sizeof choices - at, "%s%.*s", b == o->arg ? "" : bar ? ", " : " or ", (int)len, b);
            b += len + (bar ? 1 : 0);
        }
        return say(why, n, origin, "'%s' is not %s", text, choices);
    }
    case T_OUTPUTS:
        return apply_outputs_text(a, text, origin, why, n);
    case T_LAYOUT:
        if (!mb_output_builtin(text, NULL, NULL))
            return say(why, n, origin, "'%s' is not a built-in layout (hdrp-mask, gltf-orm, normal, hdrp-detail)", text);
        if (a->extra_layout_count == BAKE_MAX_OUTPUTS)
            return say(why, n, origin, "given more than %d times", BAKE_MAX_OUTPUTS);
        snprintf(a->extra_layouts[a->extra_layout_count++], sizeof a->extra_layouts[0], "%s", text);
        return 0;
    case T_DEPTH:
        if (strcmp(text, "8") && strcmp(text, "16"))
            return say(why, n, origin, "'%s' is not 8 or 16", text);
        *(int *)field = atoi(text);
        return 0;
    case T_PROGRESS:
        if (!mb_progress_parse(text, (mb_progress_mode *)field))
            return say(why, n, origin, "'%s' is not tty, json, none or auto", text);
        return 0;
    case T_JOB:
    case T_HELP:
        break;
    }
    return say(why, n, origin, "cannot be set here");
}

/* ---------------------------------------------------------------- job values */

enum { J_STRING = 1, J_INTEGER = 2, J_REAL = 4, J_BOOL = 8, J_ARRAY = 16 };
#define J_NUMBER (J_INTEGER | J_REAL)

static const struct {
    unsigned json;
    const char *expected;
} type_json[] = {
    [T_PATH] = {J_STRING, "a path (string)"},
    [T_NAME] = {J_STRING | J_INTEGER, "a name (string) or an index"},
    [T_TEXT] = {J_STRING, "a string"},
    [T_UDIM_NAME] = {J_STRING, "a file-name pattern (string)"},
    [T_SIZE] = {J_INTEGER | J_STRING, "a whole number or \"WxH\""},
    [T_INT] = {J_INTEGER, "a whole number"},
    [T_POW2] = {J_INTEGER, "a power of two"},
    [T_AO_DISTANCE] = {J_NUMBER, "a number"},
    [T_RAY] = {J_NUMBER, "a number"},
    [T_PADDING] = {J_INTEGER | J_STRING, "a whole number or \"inf\""},
    [T_SEED] = {J_INTEGER | J_STRING, "a whole number (a decimal string for 2^63 and more)"},
    [T_FLAG] = {J_BOOL, "true or false"},
    [T_SOURCE] = {J_STRING | J_NUMBER, "a source (a string, or a number in [0, 1])"},
    [T_DETAIL_NORMAL] = {J_STRING | J_NUMBER, "\"normal\", a normal-map path or a number"},
    [T_UNIT] = {J_NUMBER, "a number in [0, 1]"},
    [T_OPEN_UNIT] = {J_NUMBER, "a number in (0, 1)"},
    [T_CHOICE] = {J_STRING, "a string"},
    [T_OUTPUTS] = {J_STRING | J_ARRAY, "a list of outputs"},
    [T_LAYOUT] = {0, "nothing (a job lists its outputs)"},
    [T_DEPTH] = {J_INTEGER, "8 or 16"},
    [T_PROGRESS] = {J_STRING, "\"tty\", \"json\", \"none\" or \"auto\""},
    [T_SHARD] = {J_STRING, "\"K/N\""},
    [T_RANGE] = {J_STRING, "\"MIN,MAX\""},
    [T_JOB] = {0, "nothing (a job cannot name another job)"},
    [T_HELP] = {0, "nothing"},
};

static const char *json_kind(const json_t *v)
{
    switch (json_typeof(v)) {
    case JSON_OBJECT: return "an object";
    case JSON_ARRAY: return "a list";
    case JSON_STRING: return "a string";
    case JSON_INTEGER: return "a whole number";
    case JSON_REAL: return "a number";
    case JSON_TRUE: return "true";
    case JSON_FALSE: return "false";
    case JSON_NULL: return "null";
    }
    return "a value";
}

static unsigned json_bits(const json_t *v)
{
    return json_is_string(v) ? J_STRING : json_is_integer(v) ? J_INTEGER : json_is_real(v) ? J_REAL
           : json_is_boolean(v) ? J_BOOL : json_is_array(v) ? J_ARRAY : 0;
}

/* A scalar JSON value as the text a flag would carry. */
static int json_text(const json_t *v, char *buf, size_t n, const char **text)
{
    if (json_is_string(v)) {
        *text = json_string_value(v);
        return 1;
    }
    if (json_is_integer(v))
        snprintf(buf, n, "%lld", (long long)json_integer_value(v));
    else if (json_is_real(v))
        snprintf(buf, n, "%.17g", json_real_value(v));
    else if (json_is_boolean(v))
        snprintf(buf, n, "%s", json_is_true(v) ? "true" : "false");
    else
        return 0;
    *text = buf;
    return 1;
}

static int check_json_type(const bake_option *o, const json_t *v, const char *origin, char *why, size_t n)
{
    if (!(type_json[o->type].json & json_bits(v)))
        return say(why, n, origin, "expected %s, not %s", type_json[o->type].expected, json_kind(v));
    return 0;
}

int bake_option_apply_json(const bake_option *o, bake_args *a, const json_t *value, const char *base_dir,
                           const char *origin, char *why, size_t why_size)
{
    if (check_json_type(o, value, origin, why, why_size))
        return -1;
    if (o->type == T_OUTPUTS && json_is_array(value)) {
        bake_args_reset_outputs(a);
        size_t i;
        const json_t *item;
        json_array_foreach(value, i, item) {
            char sub[BAKE_ORIGIN_MAX];
            snprintf(sub, sizeof sub, "%s[%zu]", origin, i);
            if (bake_args_add_output_json(a, item, base_dir, sub, why, why_size))
                return -1;
        }
        return json_array_size(value) ? 0 : say(why, why_size, origin, "no outputs given");
    }
    char buf[64];
    const char *text = NULL;
    json_text(value, buf, sizeof buf, &text);
    return apply_text(o, a, text, base_dir, origin, why, why_size);
}

static int parse_format(const char *text, mb_pixel_format *f)
{
    static const struct {
        const char *name;
        mb_pixel_format f;
    } names[] = {{"u8", MB_FORMAT_U8}, {"u16", MB_FORMAT_U16}, {"half", MB_FORMAT_HALF}, {"float", MB_FORMAT_FLOAT}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i)
        if (!strcmp(text, names[i].name)) {
            *f = names[i].f;
            return 1;
        }
    return 0;
}

static int expect_string(const json_t *v, const char *origin, char *why, size_t n)
{
    return json_is_string(v) ? 0 : say(why, n, origin, "expected a string, not %s", json_kind(v));
}

/* The slot index of "r", "g", "b", "a", or -1. */
static int slot_of(const char *key)
{
    return !strcmp(key, "r") ? 0 : !strcmp(key, "g") ? 1 : !strcmp(key, "b") ? 2 : !strcmp(key, "a") ? 3 : -1;
}

static const char *const output_keys[] = {"layout", "file", "format", "depth", "size", "channels"};

int bake_args_add_output_json(bake_args *a, const json_t *value, const char *base_dir, const char *origin,
                              char *why, size_t why_size)
{
    char sub[BAKE_ORIGIN_MAX + 32];
    if (json_is_string(value))
        return add_named_output(a, json_string_value(value), origin, why, why_size);
    if (!json_is_object(value))
        return say(why, why_size, origin, "expected an output name or an object, not %s", json_kind(value));
    const char *key;
    const json_t *v;
    json_object_foreach((json_t *)value, key, v) {
        size_t k = 0;
        while (k < sizeof output_keys / sizeof output_keys[0] && strcmp(key, output_keys[k]))
            ++k;
        if (k == sizeof output_keys / sizeof output_keys[0]) {
            snprintf(sub, sizeof sub, "%s.%s", origin, key);
            const char *near = mb_closest_name(key, output_keys, sizeof output_keys / sizeof output_keys[0]);
            if (near)
                return say(why, why_size, sub, "unknown key (did you mean '%s'?)", near);
            return say(why, why_size, sub, "unknown key (layout, file, format, depth, size, channels)");
        }
    }
    /* The layout: a built-in output or layout name, or a custom layout description. */
    mb_custom_layout layout;
    memset(&layout, 0, sizeof layout);
    const char *file = NULL, *builtin = NULL;
    const json_t *jl = json_object_get(value, "layout"), *jc = json_object_get(value, "channels");
    if (jc && !json_is_object(jc)) {
        snprintf(sub, sizeof sub, "%s.channels", origin);
        return say(why, why_size, sub, "expected an object of r, g, b, a sources, not %s", json_kind(jc));
    }
    if (jl) {
        snprintf(sub, sizeof sub, "%s.layout", origin);
        if (expect_string(jl, sub, why, why_size))
            return -1;
        const char *name = json_string_value(jl);
        if (!strcmp(name, "gltf"))
            return say(why, why_size, sub, "the glTF is the output \"gltf\", not a layout");
        if (mb_output_group(name, &(int){0}))
            return say(why, why_size, sub, "'%s' is a set of outputs: list it as an output name", name);
        if (!mb_output_builtin(name, &layout, &file)) {
            mb_error err = {{0}};
            if (mb_layout_parse(name, &layout, &err) != MB_OK)
                return say(why, why_size, sub, "%s", err.message);
        } else
            builtin = name;
    } else {
        if (!jc || !json_object_size(jc))
            return say(why, why_size, origin, "an output needs a layout or channels");
        /* A map of its own channels: as many as the last one given, unset ones 0.5. */
        const char *ck;
        const json_t *cv;
        int count = 0;
        json_object_foreach((json_t *)jc, ck, cv) {
            int s = slot_of(ck);
            if (s + 1 > count)
                count = s + 1;
        }
        layout.channel_count = count ? count : 1;
        for (int c = 0; c < 4; ++c) {
            layout.slots[c].is_constant = 1;
            layout.slots[c].constant = 0.5f;
        }
        strcpy(layout.name, "custom");
    }
    const json_t *jf = json_object_get(value, "file");
    if (jf) {
        snprintf(sub, sizeof sub, "%s.file", origin);
        if (expect_string(jf, sub, why, why_size))
            return -1;
        file = json_string_value(jf);
    }
    if (!file)
        return say(why, why_size, origin, "an output with a custom layout needs a file");
    snprintf(sub, sizeof sub, "%s.file", origin);
    if (!*file || strchr(file, '/') || !strcmp(file, ".") || !strcmp(file, ".."))
        return say(why, why_size, sub, "'%s' is not a plain file name (outputs go to the output directory)", file);
    mb_output *o = new_output(a, file, origin, why, why_size);
    if (!o)
        return -1;
    o->layout = layout;
    if (builtin) {
        mb_error err = {{0}};
        if (mb_output_builtin_init(builtin, o, &err) != MB_OK)
            return say(why, why_size, origin, "%s", err.message);
    }
    const json_t *jfmt = json_object_get(value, "format"), *jd = json_object_get(value, "depth");
    if (jfmt) {
        snprintf(sub, sizeof sub, "%s.format", origin);
        if (expect_string(jfmt, sub, why, why_size))
            return -1;
        if (!parse_format(json_string_value(jfmt), &o->write.format))
            return say(why, why_size, sub, "'%s' is not u8, u16, half or float", json_string_value(jfmt));
    }
    if (jd) {
        snprintf(sub, sizeof sub, "%s.depth", origin);
        json_int_t depth = json_is_integer(jd) ? json_integer_value(jd) : 0;
        if (depth != 8 && depth != 16)
            return say(why, why_size, sub, "expected 8 or 16");
        mb_pixel_format f = depth == 16 ? MB_FORMAT_U16 : MB_FORMAT_U8;
        if (jfmt && o->write.format != f)
            return say(why, why_size, sub, "depth %d contradicts format \"%s\"", (int)depth, json_string_value(jfmt));
        o->write.format = f;
    }
    const json_t *js = json_object_get(value, "size");
    if (js) {
        snprintf(sub, sizeof sub, "%s.size", origin);
        char buf[64];
        const char *text = NULL;
        if (!(json_is_integer(js) || json_is_string(js)) || !json_text(js, buf, sizeof buf, &text))
            return say(why, why_size, sub, "expected a whole number or \"WxH\", not %s", json_kind(js));
        if (parse_size(text, &o->width, &o->height, sub, why, why_size))
            return -1;
    }
    if (jc) {
        const char *ck;
        const json_t *cv;
        json_object_foreach((json_t *)jc, ck, cv) {
            snprintf(sub, sizeof sub, "%s.channels.%s", origin, ck);
            int s = slot_of(ck);
            if (s < 0)
                return say(why, why_size, sub, "unknown channel (r, g, b or a)");
            if (s >= o->layout.channel_count)
                return say(why, why_size, sub, "layout %s has %d channel%s", o->layout.name, o->layout.channel_count,
                           o->layout.channel_count == 1 ? "" : "s");
            char buf[64];
            const char *text = NULL;
            if (!(json_is_string(cv) || json_is_number(cv)) || !json_text(cv, buf, sizeof buf, &text))
                return say(why, why_size, sub, "expected a source (a string, or a number in [0, 1]), not %s",
                           json_kind(cv));
            mb_source_parse_options po = {mb_output_slot_is_smoothness(&o->layout, s), 0, base_dir};
            mb_error err = {{0}};
            mb_source_free(&o->overrides[s]);
            if (mb_source_parse(text, &po, &o->overrides[s], NULL, &err) != MB_OK)
                return say(why, why_size, sub, "%s", err.message);
        }
    }
    return 0;
}

/* ---------------------------------------------------------------- flags */

static const bake_option *option_for_flag(const char *name, int command)
{
    for (size_t i = 0; i < OPTION_COUNT; ++i)
        if ((options[i].where & command_bit(command)) && !strcmp(options[i].name, name))
            return &options[i];
    return NULL;
}

static int takes_value(const bake_option *o)
{
    return o->type != T_FLAG && o->type != T_HELP;
}

/* Prints an option's help from column 27; a trailing "[default]" of a line is right-aligned. */
static void print_wrapped_help(FILE *f, const char *help)
{
    enum { HELP_COLUMN = 26, RIGHT_EDGE = 96 };
    const char *line = help;
    int first = 1;
    for (;;) {
        const char *nl = strchr(line, '\n');
        int len = nl ? (int)(nl - line) : (int)strlen(line);
        if (!first)
            fprintf(f, "%*s", HELP_COLUMN, "");
        int text = len, bracket = len;
        if (len > 0 && line[len - 1] == ']') {
            int open = len - 1;
            while (open > 0 && line[open] != '[')
                --open;
            if (line[open] == '[') {
                bracket = open;
                text = open;
                while (text > 0 && line[text - 1] == ' ')
                    --text;
            }
        }
        int lead = 0;
        while (lead < text && line[lead] == ' ')
            ++lead;
        fprintf(f, "%.*s", text - lead, line + lead);
        if (bracket < len) {
            int used = HELP_COLUMN + (text - lead), width = len - bracket;
            int pad = RIGHT_EDGE - used - width;
            fprintf(f, "%*s%.*s", pad > 1 ? pad : 1, "", width, line + bracket);
        }
        fputc('\n', f);
        first = 0;
        if (!nl)
            break;
        line = nl + 1;
    }
}

void bake_args_usage(int command, FILE *f)
{
    if (command == BAKE_CMD_PLAN)
        fputs("usage: maskbake plan [--job FILE] [--low LOW] [--high HIGH] [options]\n"
              "\n"
              "Prints the passes a bake with these settings would run, the output channels that need\n"
              "each, and its estimated rays, and bakes nothing (no mesh but the low poly is read, and\n"
              "that only for exact ray estimates; without --low every texel counts as covered).\n"
              "It takes the settings of 'maskbake bake'.\n",
              f);
    else
        fputs("usage: maskbake bake --low LOW --high HIGH --out DIR [options]\n"
              "       maskbake bake --job job.json [options]\n"
              "\n"
              "Bakes signals of the high poly (AO, normals, normal spread, curvature, vertex colours,\n"
              "materials) onto the low poly's UV atlas and writes, in DIR: mask.png (HDRP mask map:\n"
              "R metallic, G AO, B detail mask, A smoothness; linear), orm.png (glTF occlusion/\n"
              "roughness/metallic), normal.png (tangent-space normals), model.gltf + model.bin (or\n"
              "model.glb), report.json, and on request detail.png (HDRP detail map), ao.exr,\n"
              "coverage.exr, miss.exr. Only the passes the outputs' sources need run. DIR is created\n"
              "if missing, with its parents. Every file is written under a temporary name, then\n"
              "renamed.\n",
              f);
    for (size_t i = 0; i < OPTION_COUNT; ++i) {
        const bake_option *o = &options[i];
        if (!(o->where & command_bit(command)))
            continue;
        if (o->section)
            fprintf(f, "\n%s:\n", o->section);
        char head[64];
        snprintf(head, sizeof head, "  --%s%s%s", o->name, o->arg ? " " : "", o->arg ? o->arg : "");
        if (strlen(head) >= 26)
            fprintf(f, "%s\n%26s", head, "");
        else
            fprintf(f, "%-26s", head);
        print_wrapped_help(f, o->help);
    }
    fputs("\n"
          "sources (SRC), for the channel flags and a job's channels:\n"
          "  a constant in [0, 1]          0.5\n"
          "  a baked signal                ao, curvature, cavity, normal-variance,\n"
          "                                vertex-color.r|g|b|a, material.metallic|roughness,\n"
          "                                material.base-color.r|g|b|desaturated,\n"
          "                                material.occlusion, low-material.metallic|roughness,\n"
          "                                normal.x|y|z, bent-normal.x|y|z, thickness, height,\n"
          "                                object-normal.x|y|z, position.x|y|z, id.r|g|b\n"
          "  an image (path with / or an image extension; quote it inside a function)\n"
          "                                paint.png, maps/mask.exr:g, rough.png:invert\n"
          "  a function of sources         invert(x) remap(x, lo, hi) smoothstep(x, a, b) gamma(x, g)\n"
          "                                min(a, b) max(a, b) mul(a, b)\n"
          "  e.g. --smoothness \"min(normal-variance, invert(material.roughness))\"\n"
          "       --detail-mask vertex-color.r --metallic material.metallic\n"
          "\n"
          "job file: a JSON object whose keys are the flags with underscores (ao_distance), channel\n"
          "sources under \"channels\" (detail_mask), and \"outputs\": names or objects {\"layout\",\n"
          "\"file\", \"format\", \"depth\", \"size\", \"channels\": {\"r\", \"g\", \"b\", \"a\"}}.\n"
          "A bad key, type, source or file is exit 3 naming the key, e.g.\n"
          "outputs[1].channels.a: unknown signal 'normal-varience' (did you mean 'normal-variance'?)\n",
          f);
    if (command == BAKE_CMD_PLAN)
        fputs("\nexit codes: 0 ok, 2 usage, 3 invalid input (job file, missing file)\n", f);
    else
        fputs("\nexit codes: 0 ok, 1 failed (incl. more misses than --max-miss), 2 usage (or an output would\n"
              "overwrite an input or a file it references), 3 invalid input, 4 output not writable (or\n"
              "exists without --force)\n",
              f);
}

void bake_args_bake_options(const bake_args *a, mb_signal_set signals, mb_bake_options *opts)
{
    if (opts != &a->opts)
        *opts = a->opts;
    opts->signals = signals;
    opts->signals_given = 1;
    opts->has_base_smoothness = a->base_smoothness >= 0;
    opts->base_smoothness = a->base_smoothness >= 0 ? (float)a->base_smoothness : 0.0f;
    opts->normal_convention = a->normal_convention;
}

mb_result bake_args_check_inputs(const bake_args *a, int needs_high, mb_error *err)
{
    bake_job_view v;
    bake_args_job(a, &v);
    return mb_job_check_inputs(&v.o, needs_high, err);
}

int bake_args_writes_images(const bake_args *a)
{
    return a->command == BAKE_CMD_BAKE && a->output_count > 0;
}

void bake_args_free(bake_args *a)
{
    bake_path *paths[4] = {&a->low, &a->high, &a->cage, &a->out};
    for (int i = 0; i < 4; ++i)
        free(paths[i]->path);
    free(a->job);
    free(a->job_dir);
    mb_channel_sources_free(&a->channels);
    for (int i = 0; i < a->output_count; ++i)
        mb_output_free(&a->outputs[i]);
    memset(a, 0, sizeof *a);
}

static int has_ext(const char *name, const char *ext)
{
    size_t n = strlen(name), e = strlen(ext);
    return n > e && !strcmp(name + n - e, ext);
}

/* A quality preset fills only what was not set (zero means "not given"), so explicit flags
 * and job keys override it. Adaptive sampling (--ao-error) replaces the preset's fixed count. */
static void bake_args_apply_quality(bake_args *a)
{
    static const struct { int samples, supersample; } presets[] = {
        [BAKE_QUALITY_DRAFT] = {16, 1},
        [BAKE_QUALITY_PRODUCTION] = {256, 2},
        [BAKE_QUALITY_REFERENCE] = {4096, 4},
    };
    if (a->quality < BAKE_QUALITY_DRAFT || a->quality > BAKE_QUALITY_REFERENCE)
        return;
    if (!a->opts.samples && a->opts.ao_error == 0)
        a->opts.samples = presets[a->quality].samples;
    if (!a->opts.supersample)
        a->opts.supersample = presets[a->quality].supersample;
}

/* A height map in 8 bits has 256 levels over its range: said, not refused. */
static void warn_8bit_height(const bake_args *a, int i)
{
    const mb_output *o = &a->outputs[i];
    const int eight = o->write.format == MB_FORMAT_U8 ||
                      (o->write.format == MB_FORMAT_DEFAULT && !has_ext(o->name, ".exr"));
    int height = 0;
    for (int c = 0; c < o->layout.channel_count; ++c) {
        mb_transform xf;
        float k;
        const mb_source_expr *e = mb_output_slot_source(o, c, &a->channels, &xf, &k);
        height |= e && (e->signals & MB_SIGNAL_BIT(MB_SIG_HEIGHT));
    }
    if (eight && height)
        fprintf(a->log, "maskbake %s: warning: %s: %s holds the height in 8 bits (256 levels over its range); "
                "give it depth 16 or format half or float\n", a->command_name, a->output_origin[i], o->name);
}

/* Defaults, output paths and formats, required inputs: after the job and the flags. */
static int finish(bake_args *a)
{
    const char *cmd = a->command_name;
    char why[1024];
    if (!a->outputs_given) {
        static const char *const defaults[] = {"mask", "orm", "normal", "gltf"};
        for (size_t i = 0; i < sizeof defaults / sizeof defaults[0]; ++i)
            if (add_named_output(a, defaults[i], "the default outputs", why, sizeof why))
                return mb_cli_usage_error_to(a->log, cmd, "%s", why);
    }
    for (int i = 0; i < a->extra_layout_count; ++i) {
        mb_custom_layout layout;
        mb_output_builtin(a->extra_layouts[i], &layout, NULL);
        int present = 0;
        for (int o = 0; o < a->output_count && !present; ++o)
            present = !strcmp(a->outputs[o].layout.name, layout.name);
        if (!present && add_named_output(a, a->extra_layouts[i], "--layout", why, sizeof why))
            return mb_cli_usage_error_to(a->log, cmd, "%s", why);
    }
    a->exr_first = a->output_count;
    if (a->channels_exr && !add_ao_exr(a, "--channels-exr", why, sizeof why))
        return mb_cli_usage_error_to(a->log, cmd, "%s", why);
    bake_args_apply_quality(a);
    if ((a->opts.samples_min || a->opts.samples_max) && a->opts.ao_error == 0)
        return mb_cli_usage_error_to(a->log, cmd, "--samples-min and --samples-max need --ao-error");
    if (a->opts.samples && a->opts.ao_error != 0)
        return mb_cli_usage_error_to(a->log, cmd, "--samples and --ao-error exclude each other (use --samples-max)");
    if (a->per_material && a->material[0])
        return mb_cli_usage_error_to(a->log, cmd, "--per-material and --material exclude each other (--per-material "
                                     "bakes every material, --material one)");
    if (a->per_material && a->opts.shard_count)
        return mb_cli_usage_error_to(a->log, cmd, "--per-material and --shard exclude each other (shard a bake of one "
                                     "material with --material NAME --shard K/N)");
    if (a->groups && a->per_material)
        return mb_cli_usage_error_to(a->log, cmd, "--groups name and --per-material exclude each other");
    if (a->groups && a->udim)
        return mb_cli_usage_error_to(a->log, cmd, "--groups name and --udim exclude each other");
    if (a->groups && a->opts.shard_count)
        return mb_cli_usage_error_to(a->log, cmd, "--groups name and --shard exclude each other");
    if (a->groups && a->opts.denoise == MB_DENOISE_ON)
        return mb_cli_usage_error_to(a->log, cmd, "--groups name and --denoise on exclude each other (each group "
                                     "bakes unpadded and the filter would stop at every group's border)");
    if (!a->groups && a->group_pairs[0])
        return mb_cli_usage_error_to(a->log, cmd, "--group-pairs needs --groups name");
    if (a->udim && a->opts.shard_count)
        return mb_cli_usage_error_to(a->log, cmd, "--udim and --shard exclude each other");
    if (a->udim && a->opts.uv_wrap == MB_UV_WRAP_CLIP)
        return mb_cli_usage_error_to(a->log, cmd, "--udim and --uv-wrap clip exclude each other (--udim bakes each "
                                     "tile moved into [0, 1], as --uv-wrap repeat moves it)");
    if (a->command == BAKE_CMD_BAKE && !a->low.path)
        return mb_cli_usage_error_to(a->log, cmd, "--low is required");
    if (a->command == BAKE_CMD_BAKE && !a->out.path)
        return mb_cli_usage_error_to(a->log, cmd, "--out is required");
    if (a->quiet)
        a->progress = MB_PROGRESS_NONE;
    const uint32_t dither_seed = (uint32_t)(a->opts.seed ^ (a->opts.seed >> 32));
    for (int i = 0; i < a->output_count; ++i) {
        mb_output *o = &a->outputs[i];
        for (int j = 0; j < i; ++j)
            if (!strcmp(a->outputs[j].name, o->name)) {
                fprintf(a->log, "maskbake %s: %s: %s is also written by %s\n", cmd, a->output_origin[i], o->name,
                        a->output_origin[j]);
                return a->job ? 3 : 2;
            }
        if (o->write.format == MB_FORMAT_DEFAULT && a->depth == 16 &&
            (has_ext(o->name, ".png") || has_ext(o->name, ".tif") || has_ext(o->name, ".tiff")))
            o->write.format = MB_FORMAT_U16;
        o->write.no_dither = a->no_dither || o->no_dither;
        o->write.png_compression = a->png_compression;
        o->write.dither_seed = dither_seed;
        mb_error err = {{0}};
        warn_8bit_height(a, i);
        if (mb_image_check_format(o->name, o->write.format, &err) != MB_OK) {
            fprintf(a->log, "maskbake %s: %s: %s\n", cmd, a->output_origin[i], err.message);
            return a->job ? 3 : 2;
        }
        const char *dir = a->out.path ? a->out.path : ".";
        if (!(o->path = join_path(dir, o->name)))
            return mb_cli_fail_to(a->log, cmd, MB_ERR_NOMEM, NULL);
    }
    return 0;
}

int bake_args_parse(int argc, char **argv, int command, bake_args *a)
{
    return bake_args_parse_to(stderr, argc, argv, command, a);
}

int bake_args_parse_to(FILE *log, int argc, char **argv, int command, bake_args *a)
{
    memset(a, 0, sizeof *a);
    a->log = log ? log : stderr;
    a->command = command;
    a->command_name = command == BAKE_CMD_PLAN ? "plan" : "bake";
    a->progress = MB_PROGRESS_AUTO;
    a->max_miss = 0.5;
    a->base_smoothness = -1;
    a->depth = 8;
    const char *cmd = a->command_name;
    mb_error err = {{0}};
    if (mb_channel_sources_init(&a->channels, &err) != MB_OK)
        return mb_cli_fail_to(a->log, cmd, MB_ERR_NOMEM, &err);

    /* Every flag is read (and an unknown one refused) before anything is applied, so the job
     * can go first and the flags override it whatever their order. */
    typedef struct flag_item {
        const bake_option *o;
        const char *value;
    } flag_item;
    flag_item *items = calloc((size_t)(argc > 0 ? argc : 1), sizeof *items);
    if (!items)
        return mb_cli_fail_to(a->log, cmd, MB_ERR_NOMEM, NULL);
    int count = 0, code = 0;
    for (int i = 1; i < argc && !code; ++i) {
        const char *arg = argv[i];
        if (!strcmp(arg, "-h")) {
            bake_args_usage(command, stdout);
            code = -1;
            break;
        }
        if (strncmp(arg, "--", 2) != 0) {
            code = mb_cli_usage_error_to(a->log, cmd, "unexpected argument '%s'", arg);
            break;
        }
        /* Both "--opt value" and "--opt=value". */
        char name[64];
        const char *eq = strchr(arg, '=');
        size_t len = eq ? (size_t)(eq - arg) : strlen(arg);
        if (len - 2 >= sizeof name) {
            code = mb_cli_usage_error_to(a->log, cmd, "unknown option '%s'", arg);
            break;
        }
        memcpy(name, arg + 2, len - 2);
        name[len - 2] = 0;
        const bake_option *o = option_for_flag(name, command);
        if (!o) {
            const char *flags[OPTION_COUNT];
            size_t n = 0;
            for (size_t k = 0; k < OPTION_COUNT; ++k)
                if (options[k].where & command_bit(command))
                    flags[n++] = options[k].name;
            const char *near = mb_closest_name(name, flags, n);
            if (near)
                code = mb_cli_usage_error_to(a->log, cmd, "unknown option '--%s' (did you mean '--%s'?)", name, near);
            else
                code = mb_cli_usage_error_to(a->log, cmd, "unknown option '--%s'", name);
            break;
        }
        const char *value = eq ? eq + 1 : NULL;
        if (!takes_value(o)) {
            if (value) {
                code = mb_cli_usage_error_to(a->log, cmd, "--%s takes no value", name);
                break;
            }
            if (o->type == T_HELP) {
                bake_args_usage(command, stdout);
                code = -1;
                break;
            }
        } else if (!value) {
            if (i + 1 >= argc) {
                code = mb_cli_usage_error_to(a->log, cmd, "--%s needs a value", name);
                break;
            }
            value = argv[++i];
        }
        items[count].o = o;
        items[count].value = value;
        ++count;
    }
    for (int i = 0; i < count && !code; ++i)
        if (items[i].o->type == T_JOB) {
            free(a->job);
            if (!(a->job = malloc(strlen(items[i].value) + 1))) {
                code = mb_cli_fail_to(a->log, cmd, MB_ERR_NOMEM, NULL);
                break;
            }
            strcpy(a->job, items[i].value);
        }
    if (!code && a->job)
        code = bake_job_apply(a->job, a);
    for (int i = 0; i < count && !code; ++i) {
        const bake_option *o = items[i].o;
        if (o->type == T_JOB)
            continue;
        char origin[BAKE_ORIGIN_MAX], why[1024];
        snprintf(origin, sizeof origin, "--%s", o->name);
        if (apply_text(o, a, items[i].value ? items[i].value : "true", NULL, origin, why, sizeof why))
            code = mb_cli_usage_error_to(a->log, cmd, "%s", why);
    }
    free(items);
    if (!code)
        code = finish(a);
    if (code) {
        bake_args_free(a);
        return code;
    }
    /* Exactly the signals the outputs' sources read. */
    bake_args_bake_options(a, mb_outputs_signals(a->outputs, a->output_count, &a->channels), &a->opts);
    return 0;
}
