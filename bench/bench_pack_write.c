/* bench_pack_write.c - streamed writes of a procedural 4-channel map: seconds and peak RSS per
 * format, to show that mb_image_write_rows holds rows, not images.
 * usage: bench_pack_write [size (default 4096)] [output dir (default /tmp)] */
#define _POSIX_C_SOURCE 200809L
#include "maskbake.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static void gradient_rows(void *user, int y, float *row)
{
    const int w = *(const int *)user;
    for (int x = 0; x < w; ++x) {
        row[4 * x + 0] = (float)x / (float)w;
        row[4 * x + 1] = 0.5f + 0.4f * sinf(0.01f * (float)(x + y));
        row[4 * x + 2] = (float)y / (float)w;
        row[4 * x + 3] = 0.5012f;
    }
}

int main(int argc, char **argv)
{
    int size = argc > 1 ? atoi(argv[1]) : 4096;
    const char *dir = argc > 2 ? argv[2] : "/tmp";
    if (size <= 0)
        return 2;
    static const struct {
        const char *ext;
        mb_pixel_format format;
        int no_dither;
    } cases[] = {{"png", MB_FORMAT_U8, 0}, {"png", MB_FORMAT_U8, 1}, {"png", MB_FORMAT_U16, 0},
                 {"exr", MB_FORMAT_HALF, 0}, {"tif", MB_FORMAT_U8, 0}, {"tga", MB_FORMAT_U8, 0}};
    char path[1024];
    mb_error err = {{0}};
    /* Warm up OIIO (plugins, thread pool) so the RSS figures below are the writes' own. */
    snprintf(path, sizeof path, "%s/bench_pack_warm-%ld.png", dir, (long)getpid());
    int one = 1;
    mb_image_write_rows(path, 1, 1, 4, gradient_rows, &one, NULL, &err);
    remove(path);
    double full_mb = (double)size * size * 4 * sizeof(float) / 1048576.0;
    printf("bench_pack_write: %d x %d x 4 (a full float image would be %.0f MB); RSS after "
           "loading OIIO: %.1f MB\n", size, size, full_mb, mb_peak_rss_bytes() / 1048576.0);
    printf("%-5s %-6s %-9s %8s %10s %12s\n", "ext", "format", "dither", "seconds", "file MB",
           "peak RSS MB");
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        snprintf(path, sizeof path, "%s/bench_pack-%ld.%s", dir, (long)getpid(), cases[k].ext);
        mb_image_write_options wo = {cases[k].format, cases[k].no_dither, 1, 0, 0};
        double t0 = mb_seconds_now();
        mb_result r = mb_image_write_rows(path, size, size, 4, gradient_rows, &size, &wo, &err);
        double t1 = mb_seconds_now();
        if (r != MB_OK) {
            fprintf(stderr, "%s\n", err.message);
            return 1;
        }
        struct stat st;
        long bytes = stat(path, &st) == 0 ? (long)st.st_size : 0;
        remove(path);
        static const char *names[] = {"default", "u8", "u16", "half", "float"};
        printf("%-5s %-6s %-9s %8.2f %10.1f %12.1f\n", cases[k].ext, names[cases[k].format],
               cases[k].format == MB_FORMAT_U8 ? (cases[k].no_dither ? "rounding" : "dithered") : "-",
               t1 - t0, bytes / 1048576.0, mb_peak_rss_bytes() / 1048576.0);
    }
    return 0;
}
