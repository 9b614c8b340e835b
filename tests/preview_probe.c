/* preview_probe.c - reads an image once (mb_image_read: unassociated alpha) and reports on
 * rectangles of it, for tests/cli_preview.sh:
 *   preview_probe stats IMAGE X Y W H [X Y W H ...]
 *       one line per rectangle: "min v0 v1 v2 max v0 v1 v2" over its first 3 channels;
 *   preview_probe diff IMAGE X Y W H REF
 *       the largest |IMAGE - REF| over the rectangle, REF being W x H, in REF's first channels
 *       (up to 3: a grey tile against a one-channel image, a colour tile against RGB).
 * Exit 0, or 2 with a message for bad arguments or unreadable images. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maskbake.h"

static int read_rect(char **argv, const mb_image *im, int r[4])
{
    for (int k = 0; k < 4; ++k)
        r[k] = atoi(argv[k]);
    if (r[0] < 0 || r[1] < 0 || r[2] <= 0 || r[3] <= 0 || r[0] + r[2] > im->width || r[1] + r[3] > im->height) {
        fprintf(stderr, "preview_probe: rectangle %d %d %d %d outside %d x %d\n", r[0], r[1], r[2], r[3],
                im->width, im->height);
        return 0;
    }
    return 1;
}

static float at(const mb_image *im, int x, int y, int c)
{
    return im->pixels[((size_t)y * (size_t)im->width + (size_t)x) * (size_t)im->channels + (size_t)c];
}

int main(int argc, char **argv)
{
    const int stats = argc >= 3 && !strcmp(argv[1], "stats");
    if (!(stats && argc >= 7 && (argc - 3) % 4 == 0) && !(argc == 8 && !strcmp(argv[1], "diff"))) {
        fprintf(stderr, "usage: preview_probe stats IMAGE X Y W H [X Y W H ...] | diff IMAGE X Y W H REF\n");
        return 2;
    }
    mb_image im = {0}, ref = {0};
    mb_error err = {{0}};
    if (mb_image_read(argv[2], &im, &err) != MB_OK ||
        (!stats && mb_image_read(argv[7], &ref, &err) != MB_OK)) {
        fprintf(stderr, "preview_probe: %s\n", err.message);
        return 2;
    }
    int code = 0;
    for (int a = 3; a + 4 <= argc && !code; a += 4) {
        int r[4];
        if (!read_rect(argv + a, &im, r)) {
            code = 2;
            break;
        }
        if (!stats) {
            if (ref.width != r[2] || ref.height != r[3]) {
                fprintf(stderr, "preview_probe: %s is %d x %d, not %d x %d\n", argv[7], ref.width, ref.height,
                        r[2], r[3]);
                code = 2;
                break;
            }
            const int channels = ref.channels < 3 ? ref.channels : 3;
            float worst = 0.0f;
            for (int y = 0; y < r[3]; ++y)
                for (int x = 0; x < r[2]; ++x)
                    for (int c = 0; c < channels && c < im.channels; ++c) {
                        float d = at(&im, r[0] + x, r[1] + y, c) - at(&ref, x, y, c);
                        worst = d < 0 ? (-d > worst ? -d : worst) : (d > worst ? d : worst);
                    }
            printf("%.6f\n", worst);
            break;
        }
        float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
        for (int y = 0; y < r[3]; ++y)
            for (int x = 0; x < r[2]; ++x)
                for (int c = 0; c < 3; ++c) {
                    float v = at(&im, r[0] + x, r[1] + y, c < im.channels ? c : im.channels - 1);
                    lo[c] = v < lo[c] ? v : lo[c];
                    hi[c] = v > hi[c] ? v : hi[c];
                }
        printf("min %.6f %.6f %.6f max %.6f %.6f %.6f\n", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    }
    mb_image_free(&im);
    mb_image_free(&ref);
    return code;
}
