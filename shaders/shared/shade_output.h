// shaders/shared/shade_output.h: the fragment shaders' last step, by the pass's output mode
// (SHADE_OUTPUT_*, frame_types.h): linear radiance for an HDR target, or the tone-mapped display value.
#ifndef PRT_SHADE_OUTPUT_H
#define PRT_SHADE_OUTPUT_H
#include "shared/frame_types.h"
#include "shared/tonemap_types.h"

vec4 shadeOutput(vec3 radiance, int mode, float exposureScale, uint curve) {
    if (mode == SHADE_OUTPUT_HDR) return vec4(radiance, 1.0);
    vec3 c = clamp(toneMapCurve(radiance * exposureScale, curve), vec3(0.0), vec3(1.0));
    return vec4(mode == SHADE_OUTPUT_DISPLAY_ENCODE ? linearToSrgb(c) : c, 1.0);
}
#endif
