/* pass_mean.c - the per-texel mean shared by the passes that average their samples. */
#include "bake/pass.h"

#include <string.h>

void mb_pass_mean_begin(mb_pass_run *run, const mb_pass_texel *texel)
{
    (void)texel;
    memset(run->state, 0, sizeof(mb_pass_mean));
}

int mb_pass_mean_end(const mb_pass_run *run, const mb_pass_texel *texel, const mb_signal *signals, int n)
{
    const mb_pass_mean *m = run->state;
    for (int i = 0; i < n; ++i)
        mb_pass_put(run->setup, signals[i], texel->index,
                    m->count ? (float)(m->sum[i] / m->count) : mb_signal_neutral(signals[i]));
    return m->count > 0;
}

uint32_t mb_pass_averaging_inputs(uint32_t reads, const mb_bake_stats *resolved)
{
    return resolved->footprint_everywhere ? (reads & ~MB_INPUT_PROJECTION) | MB_INPUT_FOOTPRINT : reads;
}

uint32_t mb_pass_averaging_high_inputs(const mb_bake_stats *resolved)
{
    return mb_pass_averaging_inputs(MB_INPUT_HIGH | MB_INPUT_PROJECTION, resolved);
}
