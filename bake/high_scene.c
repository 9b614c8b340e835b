/* high_scene.c - an Embree scene of the high poly built once and shared by several bakes
 * (one per low-poly material): the same device and build options mb_bake uses, so a bake that
 * traces it gives the bits of a bake that builds its own. */
#include "bake/high_scene.h"
#include "bake/plan.h"

#include <stdlib.h>
#include <string.h>

mb_result mb_high_scene_create(const mb_mesh *high, const mb_bake_options *opts, mb_high_scene **out,
                               mb_error *err)
{
    mb_bake_options defaults;
    memset(&defaults, 0, sizeof defaults);
    if (!opts)
        opts = &defaults;
    if (!out)
        return mb_error_set(err, MB_ERR_USAGE, "bake: no scene pointer");
    *out = NULL;
    if (!high)
        return mb_error_set(err, MB_ERR_USAGE, "bake: no high poly");
    mb_result r = mb_mesh_validate(high, "high poly", 0, err);
    if (r != MB_OK)
        return r;
    mb_bake_stats st; /* the threads mb_bake would resolve */
    memset(&st, 0, sizeof st);
    if ((r = mb_bake_resolve_options(opts, &st, err)) != MB_OK)
        return r;
    mb_high_scene *s = calloc(1, sizeof *s);
    if (!s)
        return mb_error_set(err, MB_ERR_NOMEM, "bake: out of memory for the scene");
    const double t0 = mb_seconds_now();
    mb_scene_options so = {st.threads, NULL, opts->floor, 0, opts->progress, opts->progress_user};
    if ((r = mb_scene_create(&s->scene, high, &so, err)) != MB_OK || (r = mb_scene_build(&s->scene, err)) != MB_OK) {
        mb_high_scene_free(s);
        return r;
    }
    s->high = high;
    s->floor = opts->floor != 0;
    s->seconds_build = mb_seconds_now() - t0;
    *out = s;
    return MB_OK;
}

double mb_high_scene_build_seconds(const mb_high_scene *scene)
{
    return scene ? scene->seconds_build : 0;
}

void mb_high_scene_free(mb_high_scene *scene)
{
    if (!scene)
        return;
    mb_scene_free(&scene->scene);
    free(scene);
}
