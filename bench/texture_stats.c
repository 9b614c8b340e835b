/* texture_stats.c - how a baked plane follows a reference image (bench/textured_scan.sh): over
 * the texels COVERAGE marks (channel 0 above 0.5), the means of channel A of BAKED (inverted
 * with a trailing '!': 1 - value) and of channel B of REF, their correlation and RMSE.
 *
 *   texture_stats BAKED A[!] REF B COVERAGE
 *
 * The images have one size. Prints one line of key=value pairs. */
#include "maskbake.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Reads path into im; 1 (with a message) when it cannot be read or lacks channel c. */
static int read_image(const char *path, int c, mb_image *im)
{
    mb_error err = {{0}};
    if (mb_image_read(path, im, &err) != MB_OK) {
        fprintf(stderr, "texture_stats: %s\n", err.message);
        return 1;
    }
    if (c >= im->channels) {
        fprintf(stderr, "texture_stats: %s has %d channels, channel %d asked\n", path, im->channels, c);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: texture_stats BAKED A[!] REF B COVERAGE\n");
        return 2;
    }
    const int ca = atoi(argv[2]), cb = atoi(argv[4]), invert = strchr(argv[2], '!') != NULL;
    mb_image a = {0}, b = {0}, cov = {0};
    if (read_image(argv[1], ca, &a) || read_image(argv[3], cb, &b) || read_image(argv[5], 0, &cov))
        return 1;
    if (a.width != b.width || a.height != b.height || a.width != cov.width || a.height != cov.height) {
        fprintf(stderr, "texture_stats: the images differ in size\n");
        return 1;
    }
    double n = 0, sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    for (size_t i = 0; i < (size_t)a.width * (size_t)a.height; ++i) {
        if (cov.pixels[i * (size_t)cov.channels] < 0.5f)
            continue;
        const double x = invert ? 1.0 - a.pixels[i * (size_t)a.channels + (size_t)ca] : a.pixels[i * (size_t)a.channels + (size_t)ca];
        const double y = b.pixels[i * (size_t)b.channels + (size_t)cb];
        n += 1, sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y;
    }
    const double va = saa / n - (sa / n) * (sa / n), vb = sbb / n - (sb / n) * (sb / n);
    printf("texels=%.0f baked_mean=%.4f ref_mean=%.4f corr=%.4f rmse=%.4f\n", n, sa / n, sb / n,
           va > 0 && vb > 0 ? (sab / n - sa / n * sb / n) / sqrt(va * vb) : 0, sqrt((saa - 2 * sab + sbb) / n));
    mb_image_free(&a), mb_image_free(&b), mb_image_free(&cov);
    return 0;
}
