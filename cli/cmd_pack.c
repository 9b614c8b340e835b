/* cmd_pack.c - `maskbake pack`: parse arguments into mb_pack_options; pack/pack.c does the work. */
#include "cli/cli.h"
#include "maskbake/pack.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const cmd = "pack";

static void print_help(void)
{
    printf(
        "usage: maskbake pack [--layout NAME] [--r SRC] [--g SRC] [--b SRC] [--a SRC] -o OUT\n"
        "\n"
        "Packs grayscale images and constants into one linear (never sRGB) multi-channel map.\n"
        "\n"
        "layouts (--layout, default hdrp-mask):\n"
        "  hdrp-mask    R metallic, G ambient occlusion, B detail mask, A smoothness\n"
        "  hdrp-detail  R desaturated albedo, G normal Y, B smoothness, A normal X\n"
        "  gltf-orm     R occlusion, G roughness, B metallic (3 channels)\n"
        "  normal       R normal X, G normal Y, B normal Z (3 channels, tangent space)\n"
        "\n"
        "sources (SRC):\n"
        "  --r SRC, --g SRC, --b SRC, --a SRC\n"
        "               what goes into that output channel, as it should appear there:\n"
        "               a constant in [0, 1] (e.g. 1), or an image path with optional\n"
        "               modifiers :r :g :b :a (take that channel) and :invert (1 - v),\n"
        "               e.g. rough.png:invert gives smoothness from a roughness map.\n"
        "               A colour image without :r/:g/:b/:a gives its Rec.709 luminance\n"
        "               (0.2126 R + 0.7152 G + 0.0722 B on the stored values; exact when\n"
        "               R = G = B). A channel not given is 0.5, the specification's default.\n"
        "               Write ./1 for a file named 1, ./name for a file without an\n"
        "               extension. The functions of 'maskbake bake' sources apply too:\n"
        "               invert(x) remap(x, lo, hi) smoothstep(x, a, b) gamma(x, g)\n"
        "               min(a, b) max(a, b) mul(a, b), e.g. 'remap(height.exr, 0.2, 0.8)'\n"
        "               (quote paths with spaces or commas inside a function).\n"
        "  --normal MAP (hdrp-detail) tangent-space normal map, stored in [0, 1]:\n"
        "               its X (R) goes to A and its Y (G) to G\n"
        "  --albedo IMG (hdrp-detail) albedo, desaturated into R\n"
        "  --normal-y-flip\n"
        "               (hdrp-detail) DirectX-style normal map: G = 1 - Y\n"
        "\n"
        "size and output:\n"
        "  --size WxH   output size (needed when every channel is a constant);\n"
        "               default: the first image's size\n"
        "  --resize     resample images of another size (OIIO resize) and accept\n"
        "               other bit depths, instead of failing\n"
        "  --format F   u8 | u16 | half | float (default u8 for .png/.tga/.tif, half for\n"
        "               .exr); .png u8/u16, .tga u8, .tif u8/u16/float, .exr half/float\n"
        "  --no-dither  plain rounding for 8-bit output (default: deterministic dither)\n"
        "  --png-compression N\n"
        "               zlib level of a .png output, 1 (fastest) to 9 (smallest); the\n"
        "               pixels are the same at every level (default 6)\n"
        "  --dither-seed N\n"
        "               dither pattern seed (default 0); same inputs + seed = same bits\n"
        "  --force      replace OUT if it exists (an input file is never overwritten)\n"
        "  -o, --output OUT\n"
        "               .png .exr .tif .tiff or .tga, written atomically\n"
        "  -h, --help   this text\n"
        "\n"
        "All images must have the same size, and integer images the same bit depth (EXR/float\n"
        "sources mix with any), unless --resize is given.\n"
        "\n"
        "examples:\n"
        "  maskbake pack --layout hdrp-mask --r metal.png --g ao.exr --b 1 --a rough.png:invert -o mask.png\n"
        "  maskbake pack --layout hdrp-detail --albedo detail_albedo.png --normal detail_n.png \\\n"
        "      --b 0.5 -o detail.png\n"
        "  maskbake pack --layout gltf-orm --r ao.png --g rough.png --b metal.png -o orm.png\n"
        "\n"
        "exit codes: 0 ok, 1 failed, 2 usage error, 3 invalid input (unreadable image, sizes\n"
        "differ), 4 output not written (exists without --force, unwritable path)\n");
}

static int parse_size(const char *text, int *w, int *h)
{
    const char *x = strchr(text, 'x');
    if (!x)
        x = strchr(text, 'X');
    if (!x || x == text || !x[1] || x - text >= 16)
        return 0;
    char a[16];
    memcpy(a, text, (size_t)(x - text));
    a[x - text] = 0;
    long lw, lh;
    if (!mb_cli_parse_int(a, 1, 65536, &lw) || !mb_cli_parse_int(x + 1, 1, 65536, &lh))
        return 0;
    *w = (int)lw;
    *h = (int)lh;
    return 1;
}

static int parse_format(const char *text, mb_pixel_format *f)
{
    static const struct {
        const char *name;
        mb_pixel_format f;
    } names[] = {{"u8", MB_FORMAT_U8}, {"u16", MB_FORMAT_U16}, {"half", MB_FORMAT_HALF},
                 {"float", MB_FORMAT_FLOAT}};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; ++i)
        if (!strcmp(text, names[i].name)) {
            *f = names[i].f;
            return 1;
        }
    return 0;
}

enum {
    OPT_LAYOUT = 256, OPT_R, OPT_G, OPT_B, OPT_A, OPT_NORMAL, OPT_ALBEDO, OPT_FLIP, OPT_RESIZE,
    OPT_SIZE, OPT_FORMAT, OPT_NO_DITHER, OPT_SEED, OPT_FORCE, OPT_PNG_COMPRESSION
};

int mb_cmd_pack(int argc, char **argv)
{
    static const struct option long_options[] = {
        {"layout", required_argument, NULL, OPT_LAYOUT},
        {"r", required_argument, NULL, OPT_R},
        {"g", required_argument, NULL, OPT_G},
        {"b", required_argument, NULL, OPT_B},
        {"a", required_argument, NULL, OPT_A},
        {"normal", required_argument, NULL, OPT_NORMAL},
        {"albedo", required_argument, NULL, OPT_ALBEDO},
        {"normal-y-flip", no_argument, NULL, OPT_FLIP},
        {"resize", no_argument, NULL, OPT_RESIZE},
        {"size", required_argument, NULL, OPT_SIZE},
        {"format", required_argument, NULL, OPT_FORMAT},
        {"no-dither", no_argument, NULL, OPT_NO_DITHER},
        {"png-compression", required_argument, NULL, OPT_PNG_COMPRESSION},
        {"dither-seed", required_argument, NULL, OPT_SEED},
        {"force", no_argument, NULL, OPT_FORCE},
        {"output", required_argument, NULL, 'o'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    mb_pack_options *opts = calloc(1, sizeof *opts);
    if (!opts) {
        fprintf(stderr, "maskbake pack: out of memory\n");
        return 1;
    }
    const char *output = NULL;
    mb_error err = {{0}};
    int code = -1;
    int c;
    optind = 1;
    opterr = 0;
    while (code < 0 && (c = getopt_long(argc, argv, ":o:h", long_options, NULL)) != -1) {
        switch (c) {
        case OPT_LAYOUT:
            if (!mb_layout_find(optarg))
                code = mb_cli_usage_error(cmd, "unknown layout '%s' (hdrp-mask, hdrp-detail, gltf-orm, normal)",
                                          optarg);
            opts->layout = optarg;
            break;
        case OPT_R:
        case OPT_G:
        case OPT_B:
        case OPT_A: {
            const char **s = &opts->sources[c - OPT_R];
            mb_source_expr check;
            const mb_source_parse_options po = {0, 1, NULL};
            if (*s)
                code = mb_cli_usage_error(cmd, "--%c given twice", "rgba"[c - OPT_R]);
            else if (mb_source_parse(optarg, &po, &check, NULL, &err) != MB_OK)
                code = mb_cli_usage_error(cmd, "--%c: %s", "rgba"[c - OPT_R], err.message);
            mb_source_free(&check);
            *s = optarg;
            break;
        }
        case OPT_NORMAL: opts->normal_map = optarg; break;
        case OPT_ALBEDO: opts->albedo = optarg; break;
        case OPT_FLIP: opts->normal_y_flip = 1; break;
        case OPT_RESIZE: opts->resize = 1; break;
        case OPT_SIZE:
            if (!parse_size(optarg, &opts->width, &opts->height))
                code = mb_cli_usage_error(cmd, "--size: '%s' is not WxH (e.g. 2048x2048)", optarg);
            break;
        case OPT_FORMAT:
            if (!parse_format(optarg, &opts->write.format))
                code = mb_cli_usage_error(cmd, "--format: '%s' is not u8, u16, half or float", optarg);
            break;
        case OPT_NO_DITHER: opts->write.no_dither = 1; break;
        case OPT_PNG_COMPRESSION: {
            long level;
            if (!mb_cli_parse_int(optarg, 1, 9, &level))
                code = mb_cli_usage_error(cmd, "--png-compression: '%s' is not a whole number from 1 to 9", optarg);
            else
                opts->write.png_compression = (int)level;
            break;
        }
        case OPT_SEED: {
            long seed;
            if (!mb_cli_parse_int(optarg, 0, 4294967295L, &seed))
                code = mb_cli_usage_error(cmd, "--dither-seed: '%s' is not a whole number in [0, 2^32)",
                                          optarg);
            else
                opts->write.dither_seed = (uint32_t)seed;
            break;
        }
        case OPT_FORCE: opts->overwrite = 1; break;
        case 'o': output = optarg; break;
        case 'h':
            print_help();
            code = 0;
            break;
        case ':':
            code = mb_cli_usage_error(cmd, "option '%s' needs a value", argv[optind - 1]);
            break;
        default:
            code = mb_cli_usage_error(cmd, "unknown option '%s'", argv[optind - 1]);
            break;
        }
    }
    if (code < 0 && optind < argc)
        code = mb_cli_usage_error(cmd, "unexpected argument '%s'", argv[optind]);
    if (code < 0 && !output)
        code = mb_cli_usage_error(cmd, "no output given (-o OUT)");
    if (code < 0) {
        mb_pack_stats stats;
        mb_result r = mb_pack(output, opts, &stats, &err);
        if (r == MB_OK) {
            printf("%s: %d x %d, %d channels (%s)\n", output, stats.width, stats.height,
                   stats.channels, opts->layout ? opts->layout : "hdrp-mask");
            code = 0;
        } else {
            code = mb_cli_fail(cmd, r, &err);
        }
    }
    free(opts);
    return code;
}
