/* signal.c - names and neutral values of the bake's signals (contract: maskbake.h). */
#include "maskbake.h"

#include <string.h>

static const struct {
    const char *name;
    float neutral;   /* what an invalid texel holds before padding */
} signal_info[MB_SIG_COUNT] = {
    [MB_SIG_AO] = {"ao", 1.0f},
    [MB_SIG_NORMAL_VARIANCE] = {"normal-variance", 0.0f},
    [MB_SIG_FILTERED_SMOOTHNESS] = {"filtered-smoothness", 0.5f},
    [MB_SIG_CURVATURE] = {"curvature", 0.5f},
    [MB_SIG_CAVITY] = {"cavity", 0.0f},
    [MB_SIG_VERTEX_COLOR_R] = {"vertex-color.r", 0.0f},
    [MB_SIG_VERTEX_COLOR_G] = {"vertex-color.g", 0.0f},
    [MB_SIG_VERTEX_COLOR_B] = {"vertex-color.b", 0.0f},
    [MB_SIG_VERTEX_COLOR_A] = {"vertex-color.a", 0.0f},
    [MB_SIG_MATERIAL_METALLIC] = {"material.metallic", 0.0f},
    [MB_SIG_MATERIAL_ROUGHNESS] = {"material.roughness", 0.0f},
    [MB_SIG_LOW_MATERIAL_METALLIC] = {"low-material.metallic", 0.0f},
    [MB_SIG_LOW_MATERIAL_ROUGHNESS] = {"low-material.roughness", 0.0f},
    [MB_SIG_NORMAL_X] = {"normal.x", 0.5f},
    [MB_SIG_NORMAL_Y] = {"normal.y", 0.5f},
    [MB_SIG_NORMAL_Z] = {"normal.z", 1.0f},
    [MB_SIG_MATERIAL_BASE_COLOR_R] = {"material.base-color.r", 0.0f},
    [MB_SIG_MATERIAL_BASE_COLOR_G] = {"material.base-color.g", 0.0f},
    [MB_SIG_MATERIAL_BASE_COLOR_B] = {"material.base-color.b", 0.0f},
    [MB_SIG_BENT_NORMAL_X] = {"bent-normal.x", 0.5f},
    [MB_SIG_BENT_NORMAL_Y] = {"bent-normal.y", 0.5f},
    [MB_SIG_BENT_NORMAL_Z] = {"bent-normal.z", 1.0f},
    [MB_SIG_THICKNESS] = {"thickness", 0.0f},
    [MB_SIG_HEIGHT] = {"height", 0.0f},
    [MB_SIG_OBJECT_NORMAL_X] = {"object-normal.x", 0.5f},
    [MB_SIG_OBJECT_NORMAL_Y] = {"object-normal.y", 0.5f},
    [MB_SIG_OBJECT_NORMAL_Z] = {"object-normal.z", 0.5f},
    [MB_SIG_POSITION_X] = {"position.x", 0.0f},
    [MB_SIG_POSITION_Y] = {"position.y", 0.0f},
    [MB_SIG_POSITION_Z] = {"position.z", 0.0f},
    [MB_SIG_ID_R] = {"id.r", 0.0f},
    [MB_SIG_ID_G] = {"id.g", 0.0f},
    [MB_SIG_ID_B] = {"id.b", 0.0f},
    [MB_SIG_MATERIAL_BASE_COLOR_DESATURATED] = {"material.base-color.desaturated", 0.5f},
    [MB_SIG_MATERIAL_OCCLUSION] = {"material.occlusion", 1.0f},
};

const char *mb_signal_name(mb_signal s)
{
    return (unsigned)s < MB_SIG_COUNT ? signal_info[s].name : "unknown";
}

mb_signal mb_signal_from_name(const char *name)
{
    for (int s = 0; name && s < MB_SIG_COUNT; ++s)
        if (!strcmp(name, signal_info[s].name))
            return (mb_signal)s;
    return MB_SIG_COUNT;
}

float mb_signal_neutral(mb_signal s)
{
    return (unsigned)s < MB_SIG_COUNT ? signal_info[s].neutral : 0.0f;
}
