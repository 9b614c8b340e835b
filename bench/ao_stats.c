/* ao_stats.c - the figures of the real-asset measurements (bench/real_assets.sh) from a bake's
 * EXRs: over the covered texels of DIR/coverage.exr, the share of DIR/ao.exr exactly 0, its mean,
 * the share DIR/miss.exr marks; with a second folder REF (same size), the correlation and RMSE
 * of the two AO planes over the texels both cover, and the share apart by more than 0.5.
 *
 *   ao_stats DIR [REF]
 *
 * Prints one line of key=value pairs. */
#include "maskbake.h"

#include <math.h>
#include <stdio.h>

static int read_plane(const char *dir, const char *name, mb_image *im)
{
    char path[4096];
    mb_error err = {{0}};
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (mb_image_read(path, im, &err) != MB_OK) {
        fprintf(stderr, "ao_stats: %s\n", err.message);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: ao_stats DIR [REF]\n");
        return 2;
    }
    mb_image ao = {0}, cov = {0}, miss = {0}, rao = {0}, rcov = {0};
    if (read_plane(argv[1], "ao.exr", &ao) || read_plane(argv[1], "coverage.exr", &cov) ||
        read_plane(argv[1], "miss.exr", &miss))
        return 1;
    if (argc > 2 && (read_plane(argv[2], "ao.exr", &rao) || read_plane(argv[2], "coverage.exr", &rcov)))
        return 1;
    const size_t n = (size_t)ao.width * (size_t)ao.height;
    if (rao.pixels && (size_t)rao.width * (size_t)rao.height != n) {
        fprintf(stderr, "ao_stats: %s and %s differ in size\n", argv[1], argv[2]);
        return 1;
    }
    size_t covered = 0, zero = 0, missed = 0, both = 0, apart = 0;
    double sum = 0, sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, se = 0;
    for (size_t i = 0; i < n; ++i) {
        if (cov.pixels[i * cov.channels] < 0.5f)
            continue;
        const double a = ao.pixels[i * ao.channels];
        ++covered;
        zero += a == 0.0;
        sum += a;
        missed += miss.pixels[i * miss.channels] > 0.5f;
        if (!rao.pixels || rcov.pixels[i * rcov.channels] < 0.5f)
            continue;
        const double b = rao.pixels[i * rao.channels];
        ++both;
        sa += a, sb += b, saa += a * a, sbb += b * b, sab += a * b, se += (a - b) * (a - b);
        apart += fabs(a - b) > 0.5;
    }
    printf("covered=%zu zero_share=%.4f mean_ao=%.4f miss_share=%.4f", covered,
           covered ? (double)zero / covered : 0, covered ? sum / covered : 0, covered ? (double)missed / covered : 0);
    if (rao.pixels && both) {
        const double m = (double)both, cov_ab = sab / m - (sa / m) * (sb / m);
        const double va = saa / m - (sa / m) * (sa / m), vb = sbb / m - (sb / m) * (sb / m);
        printf(" ref_mean=%.4f corr=%.4f rmse=%.4f apart_0.5=%.4f", sb / m,
               va > 0 && vb > 0 ? cov_ab / sqrt(va * vb) : 0, sqrt(se / m), (double)apart / m);
    }
    printf("\n");
    mb_image_free(&ao), mb_image_free(&cov), mb_image_free(&miss), mb_image_free(&rao), mb_image_free(&rcov);
    return 0;
}
