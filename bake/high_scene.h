/* high_scene.h - the shared high-poly scene behind mb_high_scene (internal to bake/): what
 * mb_bake checks before tracing a scene it did not build. */
#ifndef MB_BAKE_HIGH_SCENE_H
#define MB_BAKE_HIGH_SCENE_H

#include "bake/scene.h"

struct mb_high_scene {
    mb_scene scene;         /* built */
    const mb_mesh *high;    /* the mesh it was built from (caller-owned) */
    int floor;              /* built with the floor quad */
    double seconds_build;
};

#endif
