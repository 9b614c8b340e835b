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

    if (radius == MB_PADDING_INFINITE) {
        for (int p = 0; p < plane_count; ++p) {
            mb_result r = mb_image_fill_holes(planes[p], valid, width, height, err);
            if (r != MB_OK)
                return r;
        }
        return MB_OK;
    }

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
