/* dilate.c - padding by frontier dilation (contract: dilate.h).
 *
 * Each pass touches only the frontier (invalid texels with a valid 8-neighbour), so the cost is
 * proportional to the texels filled, not to radius * W * H. Memory: one byte per texel of state,
 * the current and next frontier lists, and the frontier's new values (frontier * planes floats),
 * which are computed from the previous pass's state and written after the whole pass.
 */
#include "bake/dilate.h"

#include <stdlib.h>
#include <string.h>

enum { MB_TEXEL_EMPTY = 0, MB_TEXEL_VALID = 1, MB_TEXEL_QUEUED = 2 };

typedef struct mb_index_list {
    uint32_t *items;
    size_t count, capacity;
} mb_index_list;

static int mb_index_list_push(mb_index_list *list, uint32_t value)
{
    if (list->count == list->capacity) {
        size_t cap = list->capacity ? 2 * list->capacity : 1024;
        uint32_t *items = realloc(list->items, cap * sizeof *items);
        if (!items)
            return 0;
        list->items = items;
        list->capacity = cap;
    }
    list->items[list->count++] = value;
    return 1;
}

/* The 8-neighbours of texel i inside the image (not i itself) in scan order; returns how many. */
static int mb_neighbours(int width, int height, uint32_t i, uint32_t nb[8])
{
    int x = (int)(i % (uint32_t)width), y = (int)(i / (uint32_t)width), count = 0;
    for (int dy = -1; dy <= 1; ++dy) {
        int ny = y + dy;
        if (ny < 0 || ny >= height)
            continue;
        for (int dx = -1; dx <= 1; ++dx) {
            int nx = x + dx;
            if ((dx == 0 && dy == 0) || nx < 0 || nx >= width)
                continue;
            nb[count++] = (uint32_t)ny * (uint32_t)width + (uint32_t)nx;
        }
    }
    return count;
}

/* Queues every empty 8-neighbour of texel i; returns 0 when out of memory. */
static int mb_queue_neighbours(uint8_t *state, int width, int height, uint32_t i, mb_index_list *next)
{
    uint32_t nb[8];
    int count = mb_neighbours(width, height, i, nb);
    for (int k = 0; k < count; ++k)
        if (state[nb[k]] == MB_TEXEL_EMPTY) {
            state[nb[k]] = MB_TEXEL_QUEUED;
            if (!mb_index_list_push(next, nb[k]))
                return 0;
        }
    return 1;
}

/* One level of the push-pull pyramid: per texel the mean of the valid level-0 texels below it
 * (per plane) and how many there are. */
typedef struct mb_level {
    int width, height;
    float *values;     /* plane_count * width * height, plane-major */
    uint32_t *counts;  /* width * height */
} mb_level;

/* Bilinear sample of a complete level at level coordinates (x, y) (texel centres at + 0.5),
 * clamped to the edges. */
static float mb_level_sample(const mb_level *l, const float *plane, double x, double y)
{
    x -= 0.5, y -= 0.5;
    x = x < 0 ? 0 : (x > l->width - 1 ? l->width - 1 : x);
    y = y < 0 ? 0 : (y > l->height - 1 ? l->height - 1 : y);
    int x0 = (int)x, y0 = (int)y;
    int x1 = x0 + 1 < l->width ? x0 + 1 : x0, y1 = y0 + 1 < l->height ? y0 + 1 : y0;
    double fx = x - x0, fy = y - y0;
    const float *r0 = plane + (size_t)y0 * (size_t)l->width, *r1 = plane + (size_t)y1 * (size_t)l->width;
    double top = r0[x0] + fx * (r0[x1] - r0[x0]), bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
    return (float)(top + fy * (bottom - top));
}

/* Push-pull hole filling. Push: halve the resolution until one texel is left, each coarse texel
 * taking the mean of the valid texels below it (weighted by how many valid level-0 texels each
 * child holds). Pull: from the coarsest level down, every texel with nothing valid below it
 * takes the bilinear sample of the (already complete) level above, so holes get smooth blends of
 * the nearest valid values at every scale. Valid texels keep their exact values. */
static mb_result mb_push_pull(float *const *planes, int plane_count, const uint8_t *valid, int width,
                              int height, mb_error *err)
{
    mb_level levels[40];
    int count = 0;
    mb_result result = MB_OK;
    size_t n0 = (size_t)width * (size_t)height, valid_count = 0;
    for (size_t i = 0; i < n0; ++i)
        valid_count += valid[i] != 0;
    if (valid_count == 0 || valid_count == n0)
        return MB_OK; /* nothing to pull from, or nothing to fill */
    for (int w = width, h = height;;) {
        mb_level *l = &levels[count++];
        l->width = w, l->height = h;
        size_t n = (size_t)w * (size_t)h;
        l->values = malloc(n * (size_t)plane_count * sizeof *l->values);
        l->counts = malloc(n * sizeof *l->counts);
        if (!l->values || !l->counts) {
            result = mb_error_set(err, MB_ERR_NOMEM, "padding: out of memory for push-pull (%dx%d)", width, height);
            goto done;
        }
        if (count == 1) {
            for (size_t i = 0; i < n; ++i)
                l->counts[i] = valid[i] != 0;
            for (int p = 0; p < plane_count; ++p)
                for (size_t i = 0; i < n; ++i)
                    l->values[(size_t)p * n + i] = valid[i] ? planes[p][i] : 0.0f;
        } else {
            const mb_level *f = l - 1;
            size_t fn = (size_t)f->width * (size_t)f->height;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    size_t i = (size_t)y * (size_t)w + (size_t)x, kids[4];
                    int nk = 0;
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            int fx = 2 * x + dx, fy = 2 * y + dy;
                            if (fx < f->width && fy < f->height)
                                kids[nk++] = (size_t)fy * (size_t)f->width + (size_t)fx;
                        }
                    uint64_t total = 0;
                    for (int k = 0; k < nk; ++k)
                        total += f->counts[kids[k]];
                    l->counts[i] = total > UINT32_MAX ? UINT32_MAX : (uint32_t)total;
                    for (int p = 0; p < plane_count; ++p) {
                        double sum = 0;
                        for (int k = 0; k < nk; ++k)
                            sum += (double)f->values[(size_t)p * fn + kids[k]] * f->counts[kids[k]];
                        l->values[(size_t)p * n + i] = total ? (float)(sum / (double)total) : 0.0f;
                    }
                }
        }
        if (w == 1 && h == 1)
            break;
        w = (w + 1) / 2, h = (h + 1) / 2;
    }
    /* The coarsest level holds every valid texel's mean; fill downwards. */
    for (int k = count - 2; k >= 0; --k) {
        mb_level *l = &levels[k];
        const mb_level *c = &levels[k + 1];
        size_t n = (size_t)l->width * (size_t)l->height, cn = (size_t)c->width * (size_t)c->height;
        for (int y = 0; y < l->height; ++y)
            for (int x = 0; x < l->width; ++x) {
                size_t i = (size_t)y * (size_t)l->width + (size_t)x;
                if (l->counts[i])
                    continue;
                /* Texel centre (x + .5) at this level is (x + .5) / 2 one level up. */
                for (int p = 0; p < plane_count; ++p)
                    l->values[(size_t)p * n + i] =
                        mb_level_sample(c, c->values + (size_t)p * cn, (x + 0.5) / 2.0, (y + 0.5) / 2.0);
            }
    }
    for (int p = 0; p < plane_count; ++p)
        for (size_t i = 0; i < n0; ++i)
            if (!valid[i])
                planes[p][i] = levels[0].values[(size_t)p * n0 + i];
done:
    for (int k = 0; k < count; ++k) {
        free(levels[k].values);
        free(levels[k].counts);
    }
    return result;
}

mb_result mb_dilate(float *const *planes, int plane_count, const uint8_t *valid, int width,
                    int height, int radius, mb_error *err)
{
    if (radius == MB_PADDING_NONE || radius == 0 || plane_count == 0)
        return MB_OK;
    if (radius < 0 && radius != MB_PADDING_INFINITE)
        return mb_error_set(err, MB_ERR_USAGE, "padding: invalid radius %d", radius);
    if (!planes || plane_count < 0 || !valid || width <= 0 || height <= 0)
        return mb_error_set(err, MB_ERR_USAGE, "padding: invalid arguments (%dx%d, %d planes)",
                            width, height, plane_count);
    if ((uint64_t)width * (uint64_t)height > UINT32_MAX)
        return mb_error_set(err, MB_ERR_USAGE, "padding: %dx%d is too large", width, height);
    for (int p = 0; p < plane_count; ++p)
        if (!planes[p])
            return mb_error_set(err, MB_ERR_USAGE, "padding: plane %d is missing", p);

    if (radius == MB_PADDING_INFINITE)
        return mb_push_pull(planes, plane_count, valid, width, height, err);

    size_t n = (size_t)width * (size_t)height;
    uint8_t *state = malloc(n);
    mb_index_list cur = {0}, next = {0};
    float *values = NULL;
    size_t values_capacity = 0;
    mb_result result = MB_OK;
    if (!state) {
        result = mb_error_set(err, MB_ERR_NOMEM, "padding: out of memory for %dx%d", width, height);
        goto done;
    }
    for (size_t i = 0; i < n; ++i)
        state[i] = valid[i] ? MB_TEXEL_VALID : MB_TEXEL_EMPTY;
    /* The first frontier: empty texels next to valid ones, in scan order. */
    for (size_t i = 0; i < n; ++i)
        if (state[i] == MB_TEXEL_VALID && !mb_queue_neighbours(state, width, height, (uint32_t)i, &cur)) {
            result = mb_error_set(err, MB_ERR_NOMEM, "padding: out of memory for the frontier");
            goto done;
        }

    for (int pass = 0; pass < radius && cur.count > 0; ++pass) {
        if (cur.count * (size_t)plane_count > values_capacity) {
            size_t cap = cur.count * (size_t)plane_count;
            float *v = realloc(values, cap * sizeof *v);
            if (!v) {
                result = mb_error_set(err, MB_ERR_NOMEM, "padding: out of memory for the frontier");
                goto done;
            }
            values = v;
            values_capacity = cap;
        }
        /* Means from the previous pass's state only: queued texels are not yet valid. */
        for (size_t f = 0; f < cur.count; ++f) {
            uint32_t nb[8];
            int around = mb_neighbours(width, height, cur.items[f], nb), count = 0;
            for (int k = 0; k < around; ++k)
                if (state[nb[k]] == MB_TEXEL_VALID)
                    nb[count++] = nb[k];
            for (int p = 0; p < plane_count; ++p) {
                double sum = 0.0;
                for (int c = 0; c < count; ++c)
                    sum += planes[p][nb[c]];
                values[f * plane_count + p] = (float)(sum / count);
            }
        }
        next.count = 0;
        for (size_t f = 0; f < cur.count; ++f) {
            uint32_t i = cur.items[f];
            for (int p = 0; p < plane_count; ++p)
                planes[p][i] = values[f * plane_count + p];
            state[i] = MB_TEXEL_VALID;
        }
        if (pass + 1 < radius)
            for (size_t f = 0; f < cur.count; ++f)
                if (!mb_queue_neighbours(state, width, height, cur.items[f], &next)) {
                    result = mb_error_set(err, MB_ERR_NOMEM, "padding: out of memory for the frontier");
                    goto done;
                }
        mb_index_list tmp = cur;
        cur = next;
        next = tmp;
    }

done:
    free(state);
    free(cur.items);
    free(next.items);
    free(values);
    return result;
}
