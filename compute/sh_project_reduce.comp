#version 460
// sh_project_reduce.comp: adds the per-workgroup partial sums of sh_project_texels.comp, one workgroup per
// coefficient. params.height holds the number of partial sums here.
#extension GL_GOOGLE_include_directive : require
#include "shared/sh_project_types.h"

layout(local_size_x = SH_PROJECT_COMBINE_THREADS) in;
layout(set = 0, binding = 0, std430) readonly buffer Partials { vec4 partials[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Coefficients { vec4 coefficients[]; };
layout(push_constant) uniform Push { ShProjectParams params; };

shared vec3 partial[SH_PROJECT_COMBINE_THREADS];

void main() {
    uint i = gl_WorkGroupID.x;
    uint n = params.bands * params.bands;
    uint t = gl_LocalInvocationID.x;
    vec3 acc = vec3(0.0);
    for (uint g = t; g < params.height; g += SH_PROJECT_COMBINE_THREADS) acc += partials[g * n + i].rgb;
    partial[t] = acc;
    barrier();
    for (uint stride = SH_PROJECT_COMBINE_THREADS / 2; stride > 0u; stride >>= 1) {
        if (t < stride) partial[t] += partial[t + stride];
        barrier();
    }
    if (t == 0u) coefficients[i] = vec4(partial[0], 0.0);
}
